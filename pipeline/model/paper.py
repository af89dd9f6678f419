"""The paper's published numbers: its robot (Table 1, Sections 2.3 and 3.1) and its results (Section 3.2,
Table 2), for comparison and for test designs."""

from __future__ import annotations

from typing import Any

import numpy as np

SOLUTIONS = 658  # successful designs on the 1.5 mm grid
CLUSTER_SIZES = {1: 273, 2: 165, 3: 126, 4: 93}
CLUSTER_MEANS = {  # Table 2, (x_h, y_h, x_k, y_k) [mm]
    1: (25.7, -102.5, -5.6, -217.85),
    2: (13.4, -97.2, -5.5, -220.85),
    3: (24.3, -97.3, 8.6, -223.75),
    4: (14.0, -100.4, 11.7, -215.25),
}
HIP, KNEE = -125.0, -238.75  # [mm] Table 1's hip and knee in Sigma0 at theta = 0: where Table 2's means sit


def cluster_means_on(hip: float, knee: float) -> dict[int, tuple[float, float, float, float]]:
    """Table 2's means at the same place on a robot's links whose hip and knee are at these heights [mm]
    (Sigma0): each pulley keeps its offset from its joint. Table 1's robot gets Table 2's own numbers."""
    return {k: (x_h, hip + (y_h - HIP), x_k, knee + (y_k - KNEE)) for k, (x_h, y_h, x_k, y_k) in CLUSTER_MEANS.items()}


def is_table1(robot: Any) -> bool:
    """Whether a robot config is Table 1's robot (the robot the paper's count and means belong to)."""
    return not differences(robot)


CLUSTER_SDS = {  # Table 2 standard deviations [mm]
    1: (3.2, 4.6, 4.8, 4.3),
    2: (4.5, 2.9, 3.5, 2.2),
    3: (3.6, 2.5, 4.3, 2.3),
    4: (5.9, 4.6, 3.0, 5.9),
}

# Table 1 (width x depth x height [mm], mass [g]) and Sections 2.3 and 3.1, in the config's units
LINKS = {"trunk": (10.0, 20.0, 125.0, 17.0), "thigh": (30.0, 20.0, 113.75, 25.0), "shank": (20.0, 20.0, 81.25, 15.0),
         "foot": (60.0, 20.0, 15.0, 17.0), "actuator": (13.0, 20.0, 48.0, 28.0)}
P0A = (-11.5, -78.0)  # [mm] Sigma0
P3A = (-15.0, 0.0)  # [mm] from the ankle: Section 3.1's (-15, -320)
CROUCH_DEG = (120.0, -100.0, 140.0)
KP, KD = 0.01, 0.001  # [Nm/rad], [Nm/(rad/s)]
TENSION = 10.0  # [N]
PULLEYS = {"thigh_pulley": ((0.0, 30.0), (0.0, 30.0)), "shank_pulley": ((-15.0, 15.0), (0.0, 30.0))}  # from the joints


def differences(robot: Any, tension: float | None = None) -> list[str]:
    """Every number of a robot config (and, if given, the actuator's tension) that differs from Table 1 and
    Sections 2.3 and 3.1, as `key value (paper value)` [the config's units]; empty for the paper's robot."""
    out = []

    def differ(key: str, ours: Any, theirs: Any) -> None:
        ours_t, theirs_t = tuple(np.ravel(ours).tolist()), tuple(np.ravel(theirs).tolist())
        if ours_t != theirs_t:
            shown = [f"{v:g}" for v in ours_t]
            paper = [f"{v:g}" for v in theirs_t]
            out.append(f"{key} {', '.join(shown)} (paper {', '.join(paper)})")

    for name, box in LINKS.items():
        link = getattr(robot, name)
        differ(f"robot.{name}", (link.width, link.depth, link.height, link.mass), box)
    differ("robot.p0a", robot.p0a, P0A)
    differ("robot.p3a", robot.p3a, P3A)
    differ("robot.crouch_deg", robot.crouch_deg, CROUCH_DEG)
    differ("robot.kp", robot.kp, KP)
    differ("robot.kd", robot.kd, KD)
    for key, push_off in (("kp_flight", robot.kp), ("kd_flight", robot.kd)):
        if getattr(robot, key) not in (None, push_off):  # equal to the push-off gain: the paper's one pair
            out.append(f"robot.{key} {getattr(robot, key):g} (paper: none, the push-off gains throughout)")
    for key, (x, y) in PULLEYS.items():
        region = getattr(robot, key)
        differ(f"robot.{key}", (*region.x, *region.y), (*x, *y))
    if tension is not None:
        differ("actuator.tension", tension, TENSION)
    return out
