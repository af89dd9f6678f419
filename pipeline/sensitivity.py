"""`python -m pipeline.sensitivity [overrides] | --default-study`: which of the paper's unknowns decide the
result.

Morris elementary effects (SALib) of every unknown in `conf/unknowns/plausible.yaml` on the success count,
the success region's centroid, the mean jump height and the share of falls, one cached sweep of `grid`
(default `grid=screen`, 625 designs, MuJoCo) per sample point. Writes sensitivity.md, sensitivity.csv,
sensitivity_runs.csv, effects.png and sensitivity.json into the run directory
(`outputs/sensitivity/<overrides>`). Without overrides nothing starts (`--help`).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import StudyConfig
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.sim.checks import check_sweep_inputs

DEFAULT_STUDY = "--default-study"


def about(cfg: StudyConfig) -> str:
    from pipeline.unknowns import active_unknowns

    k, r, designs = len(active_unknowns(cfg)), cfg.sensitivity.trajectories, cfg.grid.designs()
    seconds = sweep_seconds(r * (k + 1) * designs, cfg.sim.engine, cfg.sim.dt, cfg.executor,
                            str(cfg.tendon.model) == "wire")
    return f"""python -m pipeline.sensitivity key=value ... | {DEFAULT_STUDY}: Morris screening of the paper's
unknowns (conf/unknowns: ranges and reasons): which of them move the success count, the success region, the
mean jump height and the share of falls. Writes sensitivity.md, sensitivity.csv and effects.png into
outputs/sensitivity/<overrides>/.

{textwrap.fill(f"Cost of the default study: r (k + 1) = {r} x {k + 1} = {r * (k + 1)} sweeps of {designs:,} "
                f"designs in {cfg.sim.engine}, {duration(seconds)} on this machine's workers (cached: the same "
                f"command again costs seconds). Without overrides nothing starts: {DEFAULT_STUDY} runs the default "
                "study.", cli.HELP_WIDTH)}

Examples:
  python -m pipeline.sensitivity grid=smoke sensitivity.trajectories=1
  python -m pipeline.sensitivity {DEFAULT_STUDY}"""


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import sensitivity

    sensitivity.write(Path(HydraConfig.get().runtime.output_dir), sensitivity.run(OmegaConf.to_object(dcfg)))


def main() -> None:
    cli.run("sensitivity", _task, check_sweep_inputs, about=about, default_flag=DEFAULT_STUDY)


if __name__ == "__main__":
    main()
