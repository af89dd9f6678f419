"""Geometry of Section 2 / Table 1 and the planar kinematics every engine shares (each engine's agreement
with it: tests/test_engines.py)."""

from __future__ import annotations

import math
import random

import pytest

from pipeline.robot import Robot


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
        assert robot.point(robot.frames(theta), 3, axis_toe) == pytest.approx(robot.paper_toe(theta), abs=1e-12)


def test_crouch_stands_flat_on_the_foot(robot: Robot):
    q = robot.crouch_pose()
    frames = robot.frames(q[3:])
    heel = robot.to_world(q, robot.point(frames, 3, robot.heel))
    toe = robot.to_world(q, robot.point(frames, 3, robot.toe))
    assert heel == pytest.approx((0.0, 0.0), abs=1e-12)
    assert toe == pytest.approx((robot.lengths[3], 0.0), abs=1e-12)  # toe ahead of the heel
    # every joint is above the ground, the ankle exactly one foot thickness up
    for j in range(1, 4):
        assert robot.to_world(q, frames[j][0])[1] > 0
    assert robot.to_world(q, frames[3][0])[1] == pytest.approx(0.015)


def test_positive_joint_angle_is_counter_clockwise(robot: Robot):
    """theta1 = +90 deg swings the thigh from pointing down to pointing forward (+X), as x = l2 sin(t1)."""
    frames = robot.frames((math.pi / 2, 0.0, 0.0))
    knee = robot.point(frames, 2, robot.joints[1])  # the knee is the shank frame's origin
    assert knee == pytest.approx((robot.lengths[1], -robot.lengths[0]))
