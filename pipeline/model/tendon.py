"""The single wire P0a-P1a-P2a-P3a and the joint torques it produces (Section 2.2).

Pulleys have zero radius and the wire is massless: L(theta) = |P1a - P0a| + |P2a - P1a| + |P3a - P2a|.
With c_i = (p_i^a - p_i) (x) e_i^b (Eq. 1, Eq. 3), dL/dtheta_i = -c_i, so `wire` (the default) is
tau = -T dL/dtheta = T c, energy-consistent; `eq1` is Eq. (1) as printed, -T (c1 - c2, c2 - c3, c3);
`eq1_flipped` its negative; `eq1_per_link` Eq. (1) read as per-link torques, = -wire (docs/physics.md;
tests/test_tendon.py pins each relation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.config import TendonModel
from pipeline.model.robot import MM, Placement, Point, Pose, Robot

DEGENERATE = 1e-9  # [m] two wire points closer than this, or a pulley on a joint axis


class DegenerateGeometry(ValueError):
    """The wire path has no direction somewhere (coinciding points, pulley on a joint axis)."""


@dataclass(frozen=True)
class Wire:
    """A wire path for one design: the four wire points in Sigma0 at theta = 0 [m]; the fixed ends
    default to the robot's P0a and P3a (a workshop ensemble moves them too)."""

    robot: Robot
    p1a: Point  # on the thigh
    p2a: Point  # on the shank
    p0a: Point | None = None  # on the actuator (trunk)
    p3a: Point | None = None  # on the foot

    def __post_init__(self) -> None:
        r = self.robot
        if self.p0a is None:
            object.__setattr__(self, "p0a", r.p0a)
        if self.p3a is None:
            object.__setattr__(self, "p3a", r.p3a)
        object.__setattr__(self, "_p0a", complex(*self.p0a))
        object.__setattr__(self, "_p1a", complex(*self.p1a))
        object.__setattr__(self, "_p2a", complex(*self.p2a))
        object.__setattr__(self, "_p3a", complex(*self.p3a))

    def world_points(self, place: Placement) -> np.ndarray:
        """P0a..P3a in the world (n x 4, complex x + i z) for placed states (`Robot.place`)."""
        r = self.robot
        return np.column_stack([r.points(place, link, p)[:, 0]
                                for link, p in ((0, self.p0a), (1, self.p1a), (2, self.p2a), (3, self.p3a))])

    def state(self, theta: tuple[float, float, float], pose: Pose | None = None) -> tuple[float, float, float, float]:
        """(L, c1, c2, c3) at joint angles theta (pass `Robot.pose(theta)` if already computed); raises
        DegenerateGeometry where e_i^b is undefined."""
        r = self.robot
        origins, _ = pose = pose if pose is not None else r.pose(theta)
        pts = (self._p0a, r.body_point(pose, 1, self._p1a), r.body_point(pose, 2, self._p2a),
               r.body_point(pose, 3, self._p3a))
        length = 0.0
        c = [0.0, 0.0, 0.0]
        for i in (1, 2, 3):
            d = pts[i - 1] - pts[i]
            seg = abs(d)
            if seg < DEGENERATE:
                raise DegenerateGeometry(f"wire points P{i - 1}a and P{i}a coincide")
            length += seg
            # (p_i^a - p_i) (x) e_i^b = Im(conj(a) b) for a = p_i^a - p_i, b = e_i^b
            c[i - 1] = ((pts[i] - origins[i]).conjugate() * d).imag / seg
        return length, c[0], c[1], c[2]

    def length(self, theta: tuple[float, float, float], pose: Pose | None = None) -> float:
        return self.state(theta, pose)[0]


def torques(model: TendonModel, tension: float, c1: float, c2: float, c3: float) -> tuple[float, float, float]:
    """Joint torques (hip, knee, ankle) [Nm] of `model` for wire terms c_i and tension T [N]."""
    if model is TendonModel.wire:
        return (tension * c1, tension * c2, tension * c3)
    if model is TendonModel.eq1:
        return (-tension * (c1 - c2), -tension * (c2 - c3), -tension * c3)
    if model is TendonModel.eq1_flipped:
        return (tension * (c1 - c2), tension * (c2 - c3), tension * c3)
    if model is TendonModel.eq1_per_link:
        return (-tension * c1, -tension * c2, -tension * c3)
    raise ValueError(f"unknown tendon model {model!r}")


def check_fixed_points(robot: Robot) -> str | None:
    """Why the fixed wire points P0a, P3a make every design degenerate, or None."""
    if math.hypot(robot.p3a[0] - robot.joints[2][0], robot.p3a[1] - robot.joints[2][1]) < DEGENERATE:
        rel = [round((p - a) / MM, 9) for p, a in zip(robot.p3a, robot.joints[2], strict=True)]
        return f"robot.p3a={rel}: the wire end lies on the ankle axis"
    if math.hypot(robot.p3a[0] - robot.p0a[0], robot.p3a[1] - robot.p0a[1]) < DEGENERATE:
        return f"robot.p0a={[v * 1e3 for v in robot.p0a]}: coincides with robot.p3a"
    return None


def check_geometry(robot: Robot, p1a: Point, p2a: Point, p0a: Point | None = None, p3a: Point | None = None
                   ) -> str | None:
    """Why this pulley placement has no well-defined wire torque at the crouch, or None.

    A pulley exactly on its joint axis makes the moment arm zero by construction, and coinciding
    consecutive points leave e_i^b undefined (Eq. 1); both are reported, never simulated."""
    for name, p, joint in (("P1a", p1a, robot.joints[0]), ("P2a", p2a, robot.joints[1])):
        if math.hypot(p[0] - joint[0], p[1] - joint[1]) < DEGENERATE:
            return f"pulley {name} lies on its joint axis"
    try:
        Wire(robot, p1a, p2a, p0a, p3a).state(robot.crouch)
    except DegenerateGeometry as err:
        return str(err)
    return None
