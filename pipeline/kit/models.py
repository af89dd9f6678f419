"""The robot as model files for other tools, written by the engines' own builders so each file is the model
the project simulates: URDF (pybullet's, with the pulleys and wire ends as frames and a visual per box) and
MJCF (MuJoCo's, the wire a spatial tendon through sites P0a..P3a with its motor, the PD as position
actuators, and a keyframe "crouch" at the run's tension)."""

from __future__ import annotations

from pipeline.sim.engine.mujoco_engine import WIRE_SITES, robot_mjcf
from pipeline.sim.engine.pybullet_engine import robot_urdf
from pipeline.sim.spec import RunSpec


def urdf_text(spec: RunSpec) -> str:
    """URDF of the spec's robot with its pulleys and wire ends as frames `p0a`..`p3a` on their links."""
    points = (spec.p0a, spec.p1a, spec.p2a, spec.p3a)
    frames = {name: (k, p) for k, (name, p) in enumerate(zip(WIRE_SITES, points, strict=True))}
    return robot_urdf(spec.robot, spec.physics.slider_mass, frames)


def mjcf_text(spec: RunSpec) -> str:
    """MJCF of the spec's robot (a MuJoCo spec: its numerics are `sim.mujoco`'s) with the design's pulleys
    (the wire's ends are the robot's P0a and P3a)."""
    return robot_mjcf(spec.robot, spec.physics, spec.p1a, spec.p2a, actuated=True, crouch_tension=spec.tension)
