"""`python -m pipeline [overrides]`: the whole study in the Hydra run directory."""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, PipelineConfig


def check_inputs(cfg: PipelineConfig) -> None:
    """Reject fixed wire points (P0a, P3a) that make every design of the grid degenerate, and an engine
    whose library cannot be loaded (before the sweep, not in every chunk)."""
    from pipeline.model.robot import build_robot
    from pipeline.model.tendon import check_fixed_points
    from pipeline.sim.libraries import library_problem

    problem = check_fixed_points(build_robot(cfg.robot)) or library_problem(str(cfg.sim.engine))
    if problem is not None:
        raise ConfigError(problem)


def _task(dcfg: DictConfig) -> None:
    from pipeline.study.dag import run_study  # imported here: bad input is reported before this costly import

    cfg: PipelineConfig = OmegaConf.to_object(dcfg)
    run_study(cfg, Path(HydraConfig.get().runtime.output_dir))


def main() -> None:
    cli.run("pipeline", _task, check_inputs)


if __name__ == "__main__":
    main()
