"""The MuJoCo engine: its wire and kinematics against the numpy model, stops, standing, energy, determinism."""

from __future__ import annotations

import json
import math
import random
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

from pipeline.config import ConfigError, DesignConfig, TendonModel  # noqa: E402
from pipeline.engine import EngineUnavailable, make_engine  # noqa: E402
from pipeline.engine.mujoco_engine import MuJoCoEngine  # noqa: E402
from pipeline.jump import Jumper, design_points, simulate  # noqa: E402
from pipeline.robot import MM, build_robot  # noqa: E402
from pipeline.tendon import Wire, torques  # noqa: E402
from tests.conftest import jump_config  # noqa: E402
from tests.test_jump import CLUSTERS  # noqa: E402


@pytest.fixture(scope="module")
def mcfg():
    return jump_config("sim=mujoco")


@pytest.fixture(scope="module")
def engine(mcfg):
    eng = make_engine(build_robot(mcfg.robot), mcfg.sim)
    yield eng
    eng.close()


def test_make_engine_builds_mujoco(engine):
    assert isinstance(engine, MuJoCoEngine)
    assert engine.model.opt.timestep == 0.001
    assert math.isclose(float(engine.model.body_mass.sum()), engine.robot.mass, rel_tol=1e-12)


def test_missing_mujoco_says_how_to_install(mcfg, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` raise ImportError
    with pytest.raises(EngineUnavailable, match=r"pip install \.\[mujoco\]"):
        make_engine(build_robot(mcfg.robot), mcfg.sim)


def test_restitution_is_rejected():
    cfg = jump_config("sim=mujoco", "sim.restitution=0.5")
    with pytest.raises(ConfigError, match="sim.restitution"):
        MuJoCoEngine(build_robot(cfg.robot), cfg.sim)


@pytest.mark.parametrize("cluster", sorted(CLUSTERS))
def test_wire_generalised_force_matches_numpy(engine, cluster):
    """MuJoCo's spatial tendon through the four sites is the numpy wire: -T dL/dq at the crouch."""
    robot, tension = engine.robot, 10.0
    p1a, p2a = design_points(CLUSTERS[cluster])
    wire = Wire(robot, p1a, p2a)
    length, c1, c2, c3 = wire.state(robot.crouch)
    expected = torques(TendonModel.wire, tension, c1, c2, c3)
    force = engine.tendon_generalized_force(robot.crouch_pose(), p1a, p2a, tension)
    for got, want in zip(force[3:], expected, strict=True):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert np.abs(force[:3]).max() < 1e-12  # an internal force: no net force or moment on the robot
    assert engine.wire_state(robot.crouch_pose(), p1a, p2a)[0] == pytest.approx(length, rel=1e-12)


def test_wire_matches_numpy_away_from_the_crouch(engine):
    robot, rng = engine.robot, random.Random(5)
    p1a, p2a = design_points(CLUSTERS[3])
    wire = Wire(robot, p1a, p2a)
    for _ in range(20):
        theta = tuple(rng.uniform(lo, hi) for lo, hi in zip(robot.stop_lower, robot.stop_upper, strict=True))
        q = (rng.uniform(-1, 1), rng.uniform(0, 1), rng.uniform(-math.pi, math.pi), *theta)
        length, dldq = engine.wire_state(q, p1a, p2a)
        want_length, c1, c2, c3 = wire.state(theta)
        assert length == pytest.approx(want_length, rel=1e-12)
        np.testing.assert_allclose(-dldq[3:], (c1, c2, c3), rtol=1e-9, atol=1e-13)


def test_kinematics_and_kinetic_energy_match_robot_model(engine, mcfg):
    robot, rng = engine.robot, random.Random(7)
    for _ in range(20):
        q = (rng.uniform(-1, 1), rng.uniform(-1, 1), *(rng.uniform(-math.pi, math.pi) for _ in range(4)))
        qd = tuple(rng.uniform(-10, 10) for _ in range(6))
        frames = robot.frames(q[3:])
        for k, (got, link) in enumerate(zip(engine.link_coms(q), robot.links, strict=True)):
            want = robot.to_world(q, robot.point(frames, k, link.com))
            assert math.dist(got, want) < 1e-12
        kinetic, _ = robot.mechanical_energy(q, qd, mcfg.sim.gravity)
        assert engine.kinetic_energy(q, qd) == pytest.approx(kinetic, rel=1e-9)


def test_reset_and_read_round_trip(engine):
    q0 = engine.robot.crouch_pose()
    engine.reset(q0)
    q, qd = engine.read()
    assert q == pytest.approx(q0, abs=1e-15) and qd == (0.0,) * 6


def test_contacts_foot_body_depth_and_tolerance(engine):
    robot = engine.robot
    q0 = robot.crouch_pose()
    for lift, tol, foot in ((0.0, 0.0005, True), (0.0004, 0.0005, True), (0.0006, 0.0005, False),
                            (0.003, 0.005, True)):
        engine.reset((q0[0], q0[1] + lift, *q0[2:]))
        c = engine.contacts(tol)
        assert (c.foot, c.body) == (foot, False), (lift, tol)
        assert c.depth == pytest.approx(0.0, abs=1e-12)
    # upside down, the trunk's tip 0.2 mm into the ground: a body contact, not a foot contact
    q = (0.0, 0.0, math.pi, 0.0, 0.0, 0.0)
    tip = min(robot.to_world(q, (dx, 0.0))[1] for dx in (-0.005, 0.005))
    engine.reset((0.0, -tip - 0.0002, math.pi, 0.0, 0.0, 0.0))
    c = engine.contacts(0.0005)
    assert (c.foot, c.body) == (False, True)
    assert c.depth == pytest.approx(0.0002, rel=1e-9)


def _com(robot, q):
    frames = robot.frames(tuple(q[3:]))
    pts = [robot.to_world(tuple(q), robot.point(frames, k, link.com)) for k, link in enumerate(robot.links)]
    return np.array([sum(link.mass * p[i] for link, p in zip(robot.links, pts, strict=True)) for i in (0, 1)]
                    ) / robot.mass


def test_stands_still_in_the_crouch_without_tension():
    """T = 0: gravity presses every joint into its crouch stop and the foot onto the ground for 1 s."""
    cfg = jump_config("sim=mujoco", "actuator.tension=0", "sim.early_stop=false", "sim.max_time=1.0")
    jumper = Jumper(cfg)
    try:
        outcome, traj = jumper.run(cfg.design, record=True)
    finally:
        jumper.close()
    robot = jumper.robot
    q = np.asarray(traj.q)
    assert len(q) == 1000 and all(traj.foot_contact) and not any(traj.body_contact)
    assert not outcome.lifted_off
    com = np.array([_com(robot, row) for row in q])
    assert np.abs(com - com[0]).max() < 1e-3  # [m]
    assert np.degrees(np.abs(q[:, 3:] - np.asarray(robot.crouch))).max() < 0.5


@pytest.mark.parametrize("cluster", sorted(CLUSTERS))
def test_joint_stops_hold(cluster, mcfg):
    """The wire drives the joints into their stops at the start and the leg slams into the straight
    stops at push-off; no recorded angle may pass a stop by more than 2 degrees."""
    jumper = Jumper(mcfg)
    try:
        outcome, traj = jumper.run(CLUSTERS[cluster], record=True)
    finally:
        jumper.close()
    robot = jumper.robot
    theta = np.asarray(traj.q)[:, 3:]
    beyond = np.maximum(theta - np.asarray(robot.stop_upper), np.asarray(robot.stop_lower) - theta)
    assert outcome.lifted_off
    assert np.degrees(beyond.max()) < 2.0


def test_energy_audit_at_small_dt():
    outcome, _ = simulate(jump_config("sim=mujoco", "sim.dt=0.0001"), CLUSTERS[1])
    assert outcome.lifted_off and outcome.wire_work > 0.2  # [J] ~ T x 30 mm
    assert outcome.energy_excess <= 0.02 * outcome.wire_work
    # the applied wire torques' work converges to T x shortening (the engine moves the joints the
    # loop commands; ~7 % apart at 1 ms from the zero-order hold)
    assert outcome.tendon_work == pytest.approx(outcome.wire_work, rel=0.02)


def test_deterministic_and_history_free(mcfg):
    designs = [CLUSTERS[1], CLUSTERS[4], DesignConfig(6.0, -110.0, 3.0, -230.0), CLUSTERS[2]]
    fresh = [json.dumps(simulate(mcfg, d)[0].as_row()) for d in designs]
    assert fresh[0] == json.dumps(simulate(mcfg, designs[0])[0].as_row())
    jumper = Jumper(mcfg)
    try:
        forward = [json.dumps(jumper.run(d)[0].as_row()) for d in designs]
        backward = [json.dumps(jumper.run(d)[0].as_row()) for d in reversed(designs)]
    finally:
        jumper.close()
    assert forward == fresh
    assert backward[::-1] == fresh


def test_mm_design_points_are_si():
    p1a, _ = design_points(CLUSTERS[1])
    assert p1a == (25.7 * MM, -102.5 * MM)
