"""What makes a configuration impossible to simulate, found before a sweep or a jump starts (not in every chunk)."""

from __future__ import annotations

import itertools

from pipeline.config import PARAMETERS, ConfigError, DesignConfig, JumpConfig
from pipeline.config.design import pulley_box
from pipeline.model.design import design_points
from pipeline.model.robot import Robot, build_robot
from pipeline.model.tendon import DegenerateGeometry, Wire, check_fixed_points, check_geometry
from pipeline.sim.libraries import library_problem


def wire_problem(robot: Robot, cfg: JumpConfig) -> str | None:
    """Why the wire cannot extend the leg anywhere in the robot's pulley regions, or None: at every corner
    and at the centre it is at least as long with the leg straight as in the crouch, so pulling it would
    fold the leg further instead of extending it."""
    box = {p: pulley_box(p, _root_=cfg) for p in PARAMETERS}
    corners = [DesignConfig(*values) for values in itertools.product(*(box[p] for p in PARAMETERS))]
    corners.append(DesignConfig(*(sum(box[p]) / 2 for p in PARAMETERS)))
    for design in corners:
        try:
            wire = Wire(robot, *design_points(design))
            if wire.length((0.0, 0.0, 0.0)) < wire.length(robot.crouch):
                return None
        except DegenerateGeometry:
            continue
    return (f"robot.p0a={list(cfg.robot.p0a)}, robot.p3a={list(cfg.robot.p3a)}: the wire cannot extend the leg: "
            "anywhere in the pulley regions it is as long with the leg straight as in the crouch")


def check_sweep_inputs(cfg: JumpConfig) -> None:
    """Reject fixed wire points (P0a, P3a) that make every design degenerate, a wire that cannot extend the
    leg, a crouch with a link in the ground (every design would start in a fall), and an engine whose library
    cannot be loaded: one ConfigError line."""
    robot = build_robot(cfg.robot)
    problem = (check_fixed_points(robot) or robot.crouch_problem() or wire_problem(robot, cfg)
               or library_problem(str(cfg.sim.engine)))
    if problem is not None:
        raise ConfigError(problem)


def check_jump_inputs(cfg: JumpConfig) -> None:
    """Reject fixed wire points, and a single design, whose wire has no defined torque, and a crouch with a
    link in the ground."""
    robot = build_robot(cfg.robot)
    problem = check_fixed_points(robot) or robot.crouch_problem()
    if problem is None:
        reason = check_geometry(robot, *design_points(cfg.design))
        if reason is not None:
            d = cfg.design
            problem = f"design=({d.x_h}, {d.y_h}, {d.x_k}, {d.y_k}) mm: {reason}"
    problem = problem or library_problem(str(cfg.sim.engine))
    if problem is not None:
        raise ConfigError(problem)
