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
from pipeline.config import ConfigError


def check_inputs(cfg) -> None:
    """Reject fixed wire points (P0a, P3a) that make every design degenerate (as `python -m pipeline`)."""
    from pipeline.model.robot import build_robot
    from pipeline.model.tendon import check_fixed_points

    problem = check_fixed_points(build_robot(cfg.robot))
    if problem is not None:
        raise ConfigError(problem)


def _task(dcfg: DictConfig) -> None:
    from pipeline.study.sensitivity import run_sensitivity

    run_sensitivity(OmegaConf.to_object(dcfg), Path(HydraConfig.get().runtime.output_dir))


def main() -> None:
    cli.run("sensitivity", _task, check_inputs)


if __name__ == "__main__":
    main()
