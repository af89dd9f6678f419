"""Geometry of Section 2 / Table 1 and the planar kinematics every engine shares (each engine's agreement
with it: tests/test_engines.py)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from pipeline.model.robot import Robot, _row_sum, _running_sum


def test_joint_positions_match_the_paper(robot: Robot):
    # Section 3.2: "the position of the hip joint is (0, -125) and that of the knee joint is (0, -238.75)"
    hip, knee, ankle = robot.joints
    assert hip == pytest.approx((0.0, -0.125))
    assert knee == pytest.approx((0.0, -0.23875))
    # P3a (-15, -320) is 15 mm behind the ankle: the ankle is at y = -320 mm
    assert ankle == pytest.approx((0.0, -0.320))
    assert robot.mass == pytest.approx(0.102)  # Table 1: 28 + 17 + 25 + 15 + 17 g


def test_toe_on_foot_axis_follows_the_papers_formula(robot: Robot):
    rng = random.Random(0)
    ankle = robot.joints[2]
    axis_toe = (ankle[0], ankle[1] - robot.lengths[3])
    for _ in range(20):
        theta = tuple(rng.uniform(-3, 3) for _ in range(3))
        sigma0 = (*robot.links[0].com, 0.0, *theta)  # trunk at rest in the world: world = Sigma0
        assert robot.world_point(sigma0, 3, axis_toe) == pytest.approx(robot.paper_toe(theta), abs=1e-12)


def test_crouch_stands_flat_on_the_foot(robot: Robot):
    q = robot.crouch_pose()
    heel = robot.world_point(q, 3, robot.heel)
    toe = robot.world_point(q, 3, robot.toe)
    assert heel == pytest.approx((0.0, 0.0), abs=1e-12)
    assert toe == pytest.approx((robot.lengths[3], 0.0), abs=1e-12)  # toe ahead of the heel
    # every joint is above the ground, the ankle exactly one foot thickness up
    for j in range(1, 4):
        assert robot.world_point(q, j, robot.joints[j - 1])[1] > 0
    assert robot.world_point(q, 3, robot.joints[3 - 1])[1] == pytest.approx(0.015)


def test_positive_joint_angle_is_counter_clockwise(robot: Robot):
    """theta1 = +90 deg swings the thigh from pointing down to pointing forward (+X), as x = l2 sin(t1)."""
    knee = robot.world_point((*robot.links[0].com, 0.0, math.pi / 2, 0.0, 0.0), 2, robot.joints[1])  # shank origin
    assert knee == pytest.approx((robot.lengths[1], -robot.lengths[0]))


def _random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, size=(n, 6)) * (0.2, 0.3, 3.0, 1.5, 1.5, 1.5)
    return q, rng.normal(size=(n, 6))


def test_trajectory_kinematics_match_the_point_by_point_model(robot: Robot):
    """`place` and what is computed from it (the rules' per-step quantities) against the plain
    one-state `world_point` kinematics and a direct sum over link centres of mass."""
    q, qd = _random_states(40, seed=3)
    place = robot.place(q)
    heel, toe, com = robot.heights_of(place)
    foot_low, body_low = robot.clearances(place)
    kinetic, potential = robot.energies(place, qd, 9.81)
    for i in range(len(q)):
        state = tuple(q[i])
        world = [[robot.world_point(state, k, p) for p in points]
                 for k, points in enumerate(_corners(link) for link in robot.links)]
        assert heel[i] == pytest.approx(robot.world_point(state, 3, robot.heel)[1], abs=1e-12)
        assert toe[i] == pytest.approx(robot.world_point(state, 3, robot.toe)[1], abs=1e-12)
        coms = [robot.world_point(state, k, link.com) for k, link in enumerate(robot.links)]
        assert com[i] == pytest.approx(sum(link.mass * c[1] for link, c in zip(robot.links, coms, strict=True))
                                       / robot.mass, abs=1e-12)
        assert foot_low[i] == pytest.approx(min(p[1] for p in world[3]), abs=1e-12)
        assert body_low[i] == pytest.approx(min(p[1] for k in (0, 1, 2) for p in world[k]), abs=1e-12)
        assert potential[i] == pytest.approx(9.81 * sum(link.mass * c[1] for link, c in
                                                        zip(robot.links, coms, strict=True)), abs=1e-12)
        assert kinetic[i] == pytest.approx(_kinetic_by_differences(robot, q[i], qd[i]), rel=1e-6)


def _corners(link) -> list[tuple[float, float]]:
    return [(cx + a * sx / 2, cy + b * sy / 2) for (cx, cy), sx, sy in link.boxes for a in (-1, 1) for b in (-1, 1)]


def _kinetic_by_differences(robot: Robot, q: np.ndarray, qd: np.ndarray, h: float = 1e-6) -> float:
    """0.5 sum (m v^2 + I omega^2) with each link CoM's velocity from central differences along qd."""
    def coms(s: np.ndarray) -> list[tuple[float, float]]:
        return [robot.world_point(tuple(s), k, link.com) for k, link in enumerate(robot.links)]

    ahead, behind = coms(q + h * qd), coms(q - h * qd)
    energy = 0.0
    for k, link in enumerate(robot.links):
        vx, vz = ((a - b) / (2 * h) for a, b in zip(ahead[k], behind[k], strict=True))
        omega = qd[2] + sum(qd[3:3 + k])
        energy += 0.5 * link.mass * (vx * vx + vz * vz) + 0.5 * link.inertia * omega**2
    return energy


def test_the_one_state_paths_equal_the_block_placement(robot: Robot):
    """The per-step wire pose (`pose`, Sigma0) and the engines' one-state `world_point` are the same
    kinematics as `place`: every link's frame and an off-axis point of each link, to 1e-15 m."""
    q, _ = _random_states(25, seed=8)
    place, sigma0 = robot.place(q), robot.place_in_sigma0(q[:, 3:])
    for i, state in enumerate(q):
        origins, rotations = robot.pose(tuple(state[3:]))
        for k, link in enumerate(robot.links):
            assert abs(origins[k] - sigma0.shift[i, k]) < 1e-15 and abs(rotations[k] - sigma0.rot[i, k]) < 1e-15
            p = (link.com[0] + 0.003, link.com[1] - 0.002)
            z = robot.points(place, k, p)[i, 0]
            assert math.dist(robot.world_point(tuple(state), k, p), (z.real, z.imag)) < 1e-15
            on_link = robot.body_point((origins, rotations), k, complex(*p))
            assert abs(on_link - robot.points(sigma0, k, p)[i, 0]) < 1e-15


@pytest.mark.parametrize("n", [1, 7, 1536])
def test_column_sums_are_numpys_bit_for_bit(n: int):
    """`place` and `energies` add 3 or 4 columns one by one instead of np.cumsum / sum(axis=1) (cheaper
    on such short rows): the same bits as numpy, over magnitudes from 1e-8 to 1e8, also on views."""
    rng = np.random.default_rng(n)
    x = rng.normal(size=(n, 9)) * 10.0 ** rng.integers(-8, 8, (n, 9))
    for rows in (x[:, :4], x[:, 2:6], np.ascontiguousarray(x[:, 5:]), x[:, 6:]):
        if rows.shape[1] == 4:
            assert np.array_equal(_row_sum(rows), rows.sum(axis=1))
        assert np.array_equal(_running_sum(rows), np.cumsum(rows, axis=1))
        z = rows + 1j * rows[::-1]
        assert np.array_equal(_running_sum(z), np.cumsum(z, axis=1))
