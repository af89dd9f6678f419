"""`python -m pipeline [overrides]`: the whole study, written into the Hydra run directory."""

from __future__ import annotations

import textwrap
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import PipelineConfig
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.sim.checks import check_sweep_inputs


def about(cfg: PipelineConfig) -> str:
    designs = cfg.grid.designs()
    seconds = sweep_seconds(designs, cfg.sim.engine, cfg.sim.dt, cfg.executor, str(cfg.tendon.model) == "wire")
    return f"""python -m pipeline [key=value ...]: the paper's study. Simulates every design of `grid`, keeps the
successes, clusters them (Table 2), re-simulates them at dt/2 and dt/4, runs the robust stage (ensembles under
tolerances), and writes report.md, tables, plots and recordings into outputs/<date>/<time>_<overrides>/.

{textwrap.fill(f"Cost: the default grid ({cfg.grid.step:g} mm, {designs:,} designs) in {cfg.sim.engine} takes "
                f"{duration(seconds)} on this machine's workers; the stability and robust stages add up to as much "
                "again (robust=off skips the latter). Every stage and chunk is cached in cache_dir: the same "
                "command again costs seconds, a killed one resumes.", cli.HELP_WIDTH)}

Examples:
  python -m pipeline grid=smoke                     81 designs, seconds
  python -m pipeline grid=coarse sim=mujoco         14,641 designs in MuJoCo
  python -m pipeline -m sim.dt=0.001,0.0005         one run per timestep (multirun)"""


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import sweep  # imported here: bad input is reported before this import

    cfg: PipelineConfig = OmegaConf.to_object(dcfg)
    sweep.write(Path(HydraConfig.get().runtime.output_dir), sweep.run(cfg))


def main() -> None:
    cli.run("pipeline", _task, check_sweep_inputs, about=about)


if __name__ == "__main__":
    main()
