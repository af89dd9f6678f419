"""The wire's torque models and exactly how the paper's Eq. (1) relates to -T dL/dtheta."""

from __future__ import annotations

import random

import pytest

from pipeline.config import TendonModel
from pipeline.model.robot import MM, Robot
from pipeline.model.tendon import Wire, check_fixed_points, check_geometry, torques

T = 10.0


def random_wires(robot: Robot, n: int, seed: int = 0):
    rng = random.Random(seed)
    for _ in range(n):
        p1a = (rng.uniform(0, 30) * MM, rng.uniform(-125, -95) * MM)
        p2a = (rng.uniform(-15, 15) * MM, rng.uniform(-238.75, -208.75) * MM)
        lo, hi = robot.stop_lower, robot.stop_upper
        theta = tuple(rng.uniform(lo[i], hi[i]) for i in range(3))
        yield Wire(robot, p1a, p2a), theta


def gradient(f, x, h=1e-6):
    out = []
    for i in range(3):
        up = list(x)
        dn = list(x)
        up[i] += h
        dn[i] -= h
        out.append((f(tuple(up)) - f(tuple(dn))) / (2 * h))
    return out


def model_torques(model, wire, theta):
    _, c1, c2, c3 = wire.state(theta)
    return torques(model, T, c1, c2, c3)


def test_wire_torque_is_minus_t_times_length_gradient(robot):
    for wire, theta in random_wires(robot, 50):
        expected = [-T * g for g in gradient(wire.length, theta)]
        got = model_torques(TendonModel.wire, wire, theta)
        scale = max(abs(v) for v in expected)
        assert got == pytest.approx(expected, rel=1e-6, abs=1e-6 * scale)


def absolute_to_relative(phi):
    return (phi[0], phi[1] - phi[0], phi[2] - phi[1])


def test_flipped_eq1_is_the_wire_force_in_absolute_link_angles(robot):
    """-Eq.(1) = -T dL/dphi with phi_i = theta_1 + ... + theta_i: Eq. (1) is a per-link formula."""
    for wire, theta in random_wires(robot, 50, seed=1):
        phi = (theta[0], theta[0] + theta[1], sum(theta))
        expected = [-T * g for g in gradient(lambda p, w=wire: w.length(absolute_to_relative(p)), phi)]
        got = model_torques(TendonModel.eq1_flipped, wire, theta)
        assert got == pytest.approx(expected, rel=1e-6, abs=1e-9)
        eq1 = model_torques(TendonModel.eq1, wire, theta)
        assert eq1 == pytest.approx([-v for v in got], rel=1e-12)


def test_eq1_per_link_is_the_negated_wire_torque(robot):
    """Eq. (1)'s tau read as torques on links 1..3 (absolute) give joint torques tau_j = sum_k>=j tau_k."""
    for wire, theta in random_wires(robot, 20, seed=2):
        eq1 = model_torques(TendonModel.eq1, wire, theta)
        per_link = model_torques(TendonModel.eq1_per_link, wire, theta)
        cumulative = [eq1[0] + eq1[1] + eq1[2], eq1[1] + eq1[2], eq1[2]]
        assert per_link == pytest.approx(cumulative, rel=1e-12, abs=1e-15)
        wire_tau = model_torques(TendonModel.wire, wire, theta)
        assert per_link == pytest.approx([-v for v in wire_tau], rel=1e-12)


def test_wire_does_virtual_work_equal_to_t_times_shortening(robot):
    """Along a small motion the wire torques' work equals T x (shortening of L)."""
    for wire, theta in random_wires(robot, 20, seed=3):
        step = (1e-5, -2e-5, 1.5e-5)
        after = tuple(theta[i] + step[i] for i in range(3))
        mid = tuple(theta[i] + step[i] / 2 for i in range(3))
        work = sum(a * b for a, b in zip(model_torques(TendonModel.wire, wire, mid), step, strict=True))
        assert work == pytest.approx(T * (wire.length(theta) - wire.length(after)), rel=1e-6)


def test_pulley_on_a_joint_axis_is_degenerate(robot):
    assert "joint axis" in check_geometry(robot, robot.joints[0], (0.0, -0.22))
    assert "joint axis" in check_geometry(robot, (0.01, -0.1), robot.joints[1])
    assert check_geometry(robot, (0.0257, -0.1025), (-0.0056, -0.21785)) is None
    assert check_fixed_points(robot) is None
