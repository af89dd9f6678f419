"""`python -m pipeline.sensitivity [overrides]`: which of the paper's unknowns decide the result.

Morris elementary effects (SALib) of every unknown in `conf/unknowns/plausible.yaml` on the success count,
the success region's centroid, the mean jump height and the share of falls, one cached sweep of `grid`
(default `grid=screen`, 625 designs, MuJoCo) per sample point. Writes sensitivity.md, sensitivity.csv,
sensitivity_runs.csv and effects.png into the run directory (`outputs/sensitivity/<overrides>`).
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.sim.checks import check_sweep_inputs


def _task(dcfg: DictConfig) -> None:
    from pipeline.analyses.sensitivity import run_sensitivity

    run_sensitivity(OmegaConf.to_object(dcfg), Path(HydraConfig.get().runtime.output_dir))


def main() -> None:
    cli.run("sensitivity", _task, check_sweep_inputs)


if __name__ == "__main__":
    main()
