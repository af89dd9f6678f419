"""Section 4's static model at the crouch: the toe force a design's wire produces, and, the other way round,
the designs whose toe force is vertical for a given K = -Fy / T (the paper's design procedure).

Eq. (3) gives the moment arms c_i = (p_i^a - p_i) (x) e_i^b at the crouch, the torque model tau = T M c,
Eq. (2) tau = J^T R (Fx, Fy) for a force on the paper's toe. With Fx = 0, c = -K M^-1 J^T R e_y: for `eq1`
exactly Eq. (4). Row 3 fixes the direction from P3a to P2a (two rays), row 2 the direction from P2a to
P1a and row 1 that from P1a to P0a: for one K the designs form curves, parametrised by how far P2a lies
along its ray. All lengths in metres, designs as (x_h, y_h, x_k, y_k) in Sigma0 at theta = 0.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from pipeline.config import TendonModel
from pipeline.model.robot import Point, Robot
from pipeline.model.tendon import torques

Box = tuple[tuple[float, float], tuple[float, float]]  # ((x_lo, x_hi), (y_lo, y_hi)) [m], Sigma0 at theta = 0


def model_matrix(model: TendonModel) -> np.ndarray:
    """M with tau = T M c for the torque model (columns: the model's response to unit c_i)."""
    return np.array([torques(model, 1.0, *np.eye(3)[i]) for i in range(3)]).T


def toe_force_map(robot: Robot) -> np.ndarray:
    """A = J^T R (3 x 2) at the robot's crouch: tau = A (Fx, Fy), Eq. (2)."""
    _, l2, l3, l4 = robot.lengths
    t1, t2, t3 = robot.crouch
    a1, a2, a3 = t1, t1 + t2, t1 + t2 + t3
    jac = np.array([
        [l2 * math.cos(a1) + l3 * math.cos(a2) + l4 * math.cos(a3), l3 * math.cos(a2) + l4 * math.cos(a3),
         l4 * math.cos(a3)],
        [l2 * math.sin(a1) + l3 * math.sin(a2) + l4 * math.sin(a3), l3 * math.sin(a2) + l4 * math.sin(a3),
         l4 * math.sin(a3)],
    ])
    rot = np.array([[math.sin(a3), math.cos(a3)], [-math.cos(a3), math.sin(a3)]])
    return jac.T @ rot


def vertical_arms(robot: Robot, model: TendonModel) -> np.ndarray:
    """v with c = -K v: the moment arms (L1, L2, L3) [m] per unit K that push the toe straight down."""
    return np.linalg.solve(model_matrix(model), toe_force_map(robot)[:, 1])


def com_ahead_of_toe(robot: Robot) -> float:
    """Horizontal distance [m] of the crouch's centre of mass ahead of the paper's toe (0: over it)."""
    place = robot.place(np.array([robot.crouch_pose()]))
    ankle = robot.joints[2]
    toe = robot.points(place, 3, (ankle[0], ankle[1] - robot.lengths[3]))[0, 0]
    return float((robot.coms(place)[0] - toe).real)


def at_crouch(robot: Robot, crouch: tuple[float, float, float]) -> Robot:
    """The robot resting in another crouch: the folding-side stops (hip and ankle upper, knee lower) at it."""
    lower, upper = list(robot.stop_lower), list(robot.stop_upper)
    upper[0], lower[1], upper[2] = crouch
    return replace(robot, crouch=tuple(crouch), stop_lower=tuple(lower), stop_upper=tuple(upper))


def crouches_over_the_toe(robot: Robot, unfold: tuple[float, ...] = (0.0, 0.1745, 0.349)) -> list[
        tuple[float, float, float]]:
    """Crouches whose centre of mass lies over the paper's toe, within the robot's stops and with no link in
    the ground, nearest the robot's own first: hip and ankle as in its crouch or unfolded by `unfold` [rad]
    each, the knee solved (by bisection between its stops) for each pair."""
    found = []
    hip0, _, ankle0 = robot.crouch
    lo, hi = robot.stop_lower[1], robot.stop_upper[1]
    for dh, da in sorted(((h, a) for h in unfold for a in unfold), key=lambda pair: pair[0] ** 2 + pair[1] ** 2):
        hip, ankle = hip0 - dh, ankle0 - da

        def offset(knee: float, hip: float = hip, ankle: float = ankle) -> float:
            return com_ahead_of_toe(replace(robot, crouch=(hip, knee, ankle)))

        lows, highs = robot.stop_lower, robot.stop_upper
        if not (lows[0] <= hip <= highs[0] and lows[2] <= ankle <= highs[2]):
            continue
        a, b = lo, hi
        if offset(a) * offset(b) > 0:
            continue
        for _ in range(60):
            mid = (a + b) / 2
            a, b = (mid, b) if (offset(mid) > 0) == (offset(a) > 0) else (a, mid)
        crouch = (hip, (a + b) / 2, ankle)
        if replace(robot, crouch=crouch).crouch_problem() is None:
            found.append(tuple(float(v) for v in crouch))
    return found


def _directions(origin: np.ndarray, reference: np.ndarray, target: float) -> np.ndarray:
    """Unit directions e (n x 2 x 2: two per origin; NaN where none) from each origin (n x 2) with
    (origin - reference) (x) e = target."""
    r = origin - reference
    norm = np.hypot(r[:, 0], r[:, 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.arcsin(target / norm)
    beta = np.arctan2(r[:, 1], r[:, 0])
    angles = np.stack([beta + delta, beta + math.pi - delta], axis=1)  # NaN where |target| > |r|
    return np.stack([np.cos(angles), np.sin(angles)], axis=2)


def locus(robot: Robot, model: TendonModel, k: float, p0a: Point, p3a: Point, reach: float = 0.25,
          samples: int = 2001) -> np.ndarray:
    """Designs (m x 4) [m] whose wire pushes the toe straight down with ratio K at the robot's crouch, P2a
    sampled along its two rays out to `reach` from P3a: each sample gives up to four P1a."""
    arms = -k * vertical_arms(robot, model)
    place = robot.place_in_sigma0(robot.crouch)
    joints = [np.array([z.real, z.imag]) for z in place.shift[0, 1:]]
    p3 = robot.points(place, 3, p3a)[0, 0]
    p3, p0 = np.array([[p3.real, p3.imag]]), np.array([p0a])
    e3 = _directions(p3, joints[2], arms[2])[0]  # (2 x 2)
    s = np.linspace(0.0, reach, samples)[1:]
    p2 = (p3[0] + s[:, None, None] * e3[None]).reshape(-1, 2)  # both rays
    e2 = _directions(p2, joints[1], arms[1])  # (n x 2 x 2)
    e1 = _directions(p0, joints[0], arms[0])[0]  # (2 x 2)
    designs = []
    for i in range(2):
        for j in range(2):  # P1a = P2a + t e2 = P0a - u e1 with t, u > 0 (Cramer's rule)
            a, b = e2[:, i], np.broadcast_to(e1[j], e2[:, i].shape)
            rhs = p0 - p2
            det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
            with np.errstate(invalid="ignore", divide="ignore"):
                t = (rhs[:, 0] * b[:, 1] - rhs[:, 1] * b[:, 0]) / det
                u = (a[:, 0] * rhs[:, 1] - a[:, 1] * rhs[:, 0]) / det
            ok = (np.abs(det) > 1e-12) & (t > 0) & (u > 0)
            p1 = p2[ok] + t[ok, None] * a[ok]
            designs.append(np.column_stack([_upright(robot, place, 1, p1), _upright(robot, place, 2, p2[ok])]))
    return np.concatenate(designs) if designs else np.empty((0, 4))


def _upright(robot: Robot, place: object, link: int, p: np.ndarray) -> np.ndarray:
    """The Sigma0 points at theta = 0 (n x 2) that the crouch carries to the points p (n x 2) of `link`."""
    z = (p[:, 0] + 1j * p[:, 1] - place.shift[0, link]) / place.rot[0, link] + complex(*robot.joints[link - 1])
    return np.column_stack([z.real, z.imag])


def inside(designs: np.ndarray, thigh: Box, shank: Box) -> np.ndarray:
    """Which designs (n x 4) [m] have P1a in the thigh box and P2a in the shank box."""
    (xh, yh), (xk, yk) = thigh, shank
    return ((designs[:, 0] >= xh[0]) & (designs[:, 0] <= xh[1]) & (designs[:, 1] >= yh[0]) & (designs[:, 1] <= yh[1])
            & (designs[:, 2] >= xk[0]) & (designs[:, 2] <= xk[1]) & (designs[:, 3] >= yk[0]) & (designs[:, 3] <= yk[1]))


def distance_to(designs: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Each design's (n x 4) distance [m] to the nearest of `points` (m x 4); inf without points."""
    if not len(points):
        return np.full(len(designs), np.inf)
    return np.sqrt(((designs[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
