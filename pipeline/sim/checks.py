"""What makes a configuration impossible to simulate, found before a sweep starts (not in every chunk)."""

from __future__ import annotations

from pipeline.config import ConfigError, JumpConfig
from pipeline.model.robot import build_robot
from pipeline.model.tendon import check_fixed_points
from pipeline.sim.libraries import library_problem


def check_sweep_inputs(cfg: JumpConfig) -> None:
    """Reject fixed wire points (P0a, P3a) that make every design degenerate, a crouch with a link in the
    ground (every design would start in a fall), and an engine whose library cannot be loaded: one
    ConfigError line."""
    robot = build_robot(cfg.robot)
    problem = check_fixed_points(robot) or robot.crouch_problem() or library_problem(str(cfg.sim.engine))
    if problem is not None:
        raise ConfigError(problem)
