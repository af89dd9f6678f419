"""The run specification: every number one simulated jump needs, in SI, built once from the config.

`run_spec` converts the config's units (mm, g, degrees) here, the robot's through `build_robot`.
Engines, loops, rules and recordings read a `RunSpec`, never the config. A spec is immutable; every
variation of a run (a design, a timestep, friction, tension, the wire's ends) is one of its `with_*`
helpers, so each unit converts in one place.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, replace
from typing import Any

from pipeline.config import ENGINES, DesignConfig, EngineName, JumpConfig, TendonModel
from pipeline.config.sim import block
from pipeline.model.design import design_of_points, design_points
from pipeline.model.robot import MM, Point, Robot, build_robot
from pipeline.model.tendon import Wire


@dataclass(frozen=True)
class Physics:
    """What an engine instance is built from: the robot and the engine's numerics (conf/sim)."""

    engine: EngineName
    robot: Robot
    dt: float  # [s]
    gravity: float  # [m/s^2]
    friction: float  # Coulomb mu, links on the ground
    restitution: float
    solver_iterations: int
    max_joint_velocity: float  # [rad/s] pybullet's clamp
    slider_mass: float  # [kg] pybullet's planar sliders
    settings: Any  # the engine's own settings block (`sim.<engine>`, copied), or None

    def engine_key(self, per_slot: bool = False) -> Physics:
        """What an engine instance cannot change between runs: everything but the friction, which
        every engine sets per run (an ensemble varies it without rebuilding models); with `per_slot`
        (an engine that runs the wire itself) not the link masses, crouch and stops either (`Robot.frame`)."""
        return replace(self, friction=0.0, robot=self.robot.frame() if per_slot else self.robot)


@dataclass(frozen=True)
class Limits:
    """The outcome rules' thresholds (conf/outcome) and how long a run may last."""

    height_threshold: float  # [m] a success must jump higher
    contact_distance: float  # [m] closer to the ground counts as contact
    liftoff_timeout: float  # [s] no lift-off by then: no_liftoff
    settle_speed: float  # [m/s] landed and settled below this speed ...
    settle_time: float  # [s] ... for this long
    unstable_speed: float  # [m/s] faster: a numerical blow-up
    unstable_penetration: float  # [m] deeper into the ground: a numerical blow-up
    max_time: float  # [s] hard end of a run
    early_stop: bool  # end a run once its outcome is decided


@dataclass(frozen=True)
class RunSpec:
    """One simulated jump: the design's pulleys, the wire, the physics and the outcome rules."""

    physics: Physics
    limits: Limits
    tendon: TendonModel
    tension: float  # [N]
    stroke: float  # [m] wire shortening after which the actuator stops pulling (inf: no stroke limit)
    p1a: Point  # [m] thigh pulley, Sigma0 at theta = 0
    p2a: Point  # [m] shank pulley
    p0a: Point  # [m] the wire's fixed ends: on the actuator (robot.p0a unless a run moves it) ...
    p3a: Point  # [m] ... and on the foot (robot.p3a)

    @property
    def robot(self) -> Robot:
        return self.physics.robot

    @property
    def dt(self) -> float:
        return self.physics.dt

    @property
    def native(self) -> bool:
        """Whether the engine can run this wire itself (MuJoCo's tendon) instead of Python torques."""
        return ENGINES[str(self.physics.engine)].native_wire and self.tendon == TendonModel.wire

    def wire(self) -> Wire:
        """This run's wire path through its four points."""
        return Wire(self.robot, self.p1a, self.p2a, self.p0a, self.p3a)

    def design(self) -> DesignConfig:
        """The run's pulleys as a design [mm]."""
        return design_of_points(self.p1a, self.p2a)

    def with_design(self, design: DesignConfig) -> RunSpec:
        """The same run with a design's pulleys (mm in the design, m in the spec)."""
        p1a, p2a = design_points(design)
        return replace(self, p1a=p1a, p2a=p2a)

    def with_pulleys(self, p1a: Point, p2a: Point) -> RunSpec:
        return replace(self, p1a=p1a, p2a=p2a)

    def with_wire_ends(self, p0a: Point, p3a: Point) -> RunSpec:
        return replace(self, p0a=p0a, p3a=p3a)

    def with_tension(self, tension: float) -> RunSpec:
        return replace(self, tension=float(tension))

    def with_friction(self, mu: float) -> RunSpec:
        return replace(self, physics=replace(self.physics, friction=float(mu)))

    def with_robot(self, robot: Robot) -> RunSpec:
        """The same run with a varied robot (`Robot.with_link_masses`, `Robot.with_crouch`)."""
        return replace(self, physics=replace(self.physics, robot=robot))

    def with_dt(self, dt: float) -> RunSpec:
        return replace(self, physics=replace(self.physics, dt=float(dt)))

    def sweep_key(self) -> RunSpec:
        """What a sweep's results depend on: everything but the pulleys, which each design sets."""
        return self.with_pulleys((0.0, 0.0), (0.0, 0.0))


def run_spec(cfg: JumpConfig, design: DesignConfig | None = None) -> RunSpec:
    """The spec of `cfg` for `design` (default `cfg.design`)."""
    sim, out, act = cfg.sim, cfg.outcome, cfg.actuator
    physics = Physics(
        engine=EngineName(str(sim.engine)), robot=build_robot(cfg.robot, out.fall_links), dt=float(sim.dt),
        gravity=float(sim.gravity), friction=float(sim.friction), restitution=float(sim.restitution),
        solver_iterations=int(sim.solver_iterations), max_joint_velocity=float(sim.max_joint_velocity),
        slider_mass=float(sim.slider_mass), settings=copy.deepcopy(block(sim)))
    limits = Limits(
        height_threshold=out.height_threshold * MM, contact_distance=out.contact_distance * MM,
        liftoff_timeout=float(out.liftoff_timeout), settle_speed=float(out.settle_speed),
        settle_time=float(out.settle_time), unstable_speed=float(out.unstable_speed),
        unstable_penetration=out.unstable_penetration * MM, max_time=float(sim.max_time),
        early_stop=bool(sim.early_stop))
    p1a, p2a = design_points(cfg.design if design is None else design)
    return RunSpec(physics=physics, limits=limits, tendon=TendonModel(cfg.tendon.model), tension=float(act.tension),
                   stroke=act.stroke * MM if act.stroke_limit else math.inf, p1a=p1a, p2a=p2a,
                   p0a=physics.robot.p0a, p3a=physics.robot.p3a)
