"""The ODE engine: kinematics, masses and torques against the numpy model, contacts, stops, standing,
energy, determinism. ODE's Python bindings are required (CI installs Debian's python3-pyode): not skipped."""

from __future__ import annotations

import json
import math
import random
import re
import subprocess
import sys

import numpy as np
import pytest

from pipeline.config import ConfigError, DesignConfig
from pipeline.engine import EngineUnavailable, make_engine
from pipeline.engine.ode_engine import MISSING_ODE, OdeEngine
from pipeline.jump import Jumper, simulate
from pipeline.robot import build_robot
from tests.conftest import jump_config

CLUSTERS = {  # Table 2 means [mm]
    1: DesignConfig(25.7, -102.5, -5.6, -217.85),
    2: DesignConfig(13.4, -97.2, -5.5, -220.85),
    3: DesignConfig(24.3, -97.3, 8.6, -223.75),
    4: DesignConfig(14.0, -100.4, 11.7, -215.25),
}


@pytest.fixture(scope="module")
def ocfg():
    return jump_config("sim=ode")


@pytest.fixture(scope="module")
def engine(ocfg):
    eng = make_engine(build_robot(ocfg.robot), ocfg.sim)
    yield eng
    eng.close()


def _random_state(robot, rng, inside_stops=False):
    if inside_stops:
        theta = [rng.uniform(lo + 0.1, hi - 0.1) for lo, hi in zip(robot.stop_lower, robot.stop_upper, strict=True)]
    else:
        theta = [rng.uniform(-3.0, 3.0) for _ in range(3)]
    q = (rng.uniform(-1, 1), rng.uniform(0.5, 1.5), rng.uniform(-math.pi, math.pi), *theta)
    return q, tuple(rng.uniform(-10, 10) for _ in range(6))


def test_make_engine_builds_ode(engine):
    assert isinstance(engine, OdeEngine)
    assert engine.world.getGravity() == (0.0, -9.81, 0.0)
    masses = [body.getMass().mass for body in engine.bodies]
    assert math.isclose(sum(masses), engine.robot.mass, rel_tol=1e-12)


def test_missing_ode_says_how_to_install(ocfg, monkeypatch):
    monkeypatch.setitem(sys.modules, "ode", None)  # makes `import ode` raise ImportError, also on the retry
    with pytest.raises(EngineUnavailable) as err:
        make_engine(build_robot(ocfg.robot), ocfg.sim)
    assert str(err.value) == MISSING_ODE and "apt-get install python3-pyode" in MISSING_ODE


@pytest.mark.parametrize("override", ["sim.ode.erp=0", "sim.ode.contact_erp=1.5", "sim.ode.cfm=-1e-9",
                                      "sim.ode.max_contacts=0", "sim.ode.stop_margin=0.1"])
def test_bad_ode_settings_are_rejected(override):
    cfg = jump_config("sim=ode", override)
    with pytest.raises(ConfigError, match=re.escape(override.split("=")[0] + "=")):
        OdeEngine(build_robot(cfg.robot), cfg.sim)


def test_kinematics_and_kinetic_energy_match_robot_model(engine, ocfg):
    """Body CoMs at q (reset), q and qd read back (ODE's hinge angles and rates: the sign mapping), and
    the kinetic energy of ODE's bodies (ODE's masses and inertias) against `Robot`."""
    robot, rng = engine.robot, random.Random(7)
    for _ in range(20):
        q, qd = _random_state(robot, rng)
        engine.set_state(q, qd)
        frames = robot.frames(q[3:])
        for k, (got, link) in enumerate(zip(engine.link_coms(), robot.links, strict=True)):
            assert math.dist(got, robot.to_world(q, robot.point(frames, k, link.com))) < 1e-12
        got_q, got_qd = engine.read()
        assert got_q == pytest.approx(q, abs=1e-12)
        assert got_qd == pytest.approx(qd, abs=1e-12)
        kinetic, _ = robot.mechanical_energy(q, qd, ocfg.sim.gravity)
        assert engine.kinetic_energy() == pytest.approx(kinetic, rel=1e-9)


def _mass_matrix_and_gravity(robot, q, g):
    """M(q) from the numpy kinetic energy (polarisation) and the gravity force -dV/dq (central differences)."""
    ke = [[0.0] * 6 for _ in range(6)]
    eye = np.eye(6)
    for i in range(6):
        for j in range(6):
            ke[i][j] = robot.mechanical_energy(q, tuple(eye[i] + eye[j]), g)[0]
    m = np.array([[ke[i][j] - 0.25 * ke[i][i] - 0.25 * ke[j][j] for j in range(6)] for i in range(6)])
    h = 1e-6
    grav = np.array([-(robot.mechanical_energy(tuple(np.add(q, h * eye[i])), (0.0,) * 6, g)[1]
                       - robot.mechanical_energy(tuple(np.add(q, -h * eye[i])), (0.0,) * 6, g)[1]) / (2 * h)
                     for i in range(6)])
    return m, grav


def test_hinge_torques_give_the_numpy_accelerations(engine, ocfg):
    """From rest in the air, one step of joint torques tau: qd = dt M(q)^-1 (tau + gravity) (the torques'
    sign, the hinges' zero and ODE's dynamics against the numpy model)."""
    robot, rng, dt, g = engine.robot, random.Random(3), ocfg.sim.dt, ocfg.sim.gravity
    for _ in range(5):
        q, _ = _random_state(robot, rng, inside_stops=True)
        tau = tuple(rng.uniform(-0.05, 0.05) for _ in range(3))
        engine.reset(q)
        engine.step(tau)
        _, qd = engine.read()
        m, grav = _mass_matrix_and_gravity(robot, q, g)
        want = dt * np.linalg.solve(m, grav + np.array([0.0, 0.0, 0.0, *tau]))
        np.testing.assert_allclose(qd, want, rtol=1e-5, atol=1e-9)


def test_reset_and_read_round_trip(engine):
    q0 = engine.robot.crouch_pose()
    engine.reset(q0)
    q, qd = engine.read()
    assert q == pytest.approx(q0, abs=1e-14) and qd == (0.0,) * 6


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
    cfg = jump_config("sim=ode", "actuator.tension=0", "sim.early_stop=false", "sim.max_time=1.0")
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
def test_joint_stops_hold(cluster, ocfg):
    """The wire drives the joints into their stops at the start and the leg slams into the straight
    stops at push-off. ODE, as with contacts, catches a stop only once passed, so a joint hitting it at
    rate w overshoots by up to w dt for one step: cluster 2's hip hits the straight stop at 47 rad/s,
    2.05 deg at 1 ms (0.54 deg at 0.5 ms). Then the stop's ERP pushes it back within a few steps."""
    jumper = Jumper(ocfg)
    try:
        outcome, traj = jumper.run(CLUSTERS[cluster], record=True)
    finally:
        jumper.close()
    robot = jumper.robot
    theta = np.asarray(traj.q)[:, 3:]
    beyond = np.degrees(np.maximum(theta - np.asarray(robot.stop_upper), np.asarray(robot.stop_lower) - theta))
    assert outcome.lifted_off
    assert beyond.max() < 2.5
    assert (beyond.max(axis=1) > 0.5).sum() <= 5  # [steps]
    assert beyond[:2].max() < 0.01  # sim.ode.stop_margin: the stops hold the crouch from the first step


def test_stays_in_the_plane(ocfg):
    """Every body keeps z = 0 and turns about z only through a whole jump (Plane2D + hinges)."""
    jumper = Jumper(ocfg)
    try:
        jumper.run(CLUSTERS[3])
        for body in jumper.engine.bodies:
            _, qx, qy, _ = body.getQuaternion()
            assert abs(body.getPosition()[2]) < 1e-9 and max(abs(qx), abs(qy)) < 1e-9
    finally:
        jumper.close()


def test_energy_audit_at_small_dt():
    outcome, _ = simulate(jump_config("sim=ode", "sim.dt=0.0001"), CLUSTERS[1])
    assert outcome.lifted_off and outcome.wire_work > 0.2  # [J] ~ T x 30 mm
    assert outcome.energy_excess <= 0.02 * outcome.wire_work
    # the applied wire torques' work converges to T x shortening (the engine moves the joints the
    # loop commands)
    assert outcome.tendon_work == pytest.approx(outcome.wire_work, rel=0.02)


def test_deterministic_and_history_free(ocfg):
    designs = [CLUSTERS[1], CLUSTERS[4], DesignConfig(6.0, -110.0, 3.0, -230.0), CLUSTERS[2],
               DesignConfig(15.0, -125.0, -15.0, -238.75)]  # the last never lifts off: 0.5 s on the ground
    fresh = [json.dumps(simulate(ocfg, d)[0].as_row()) for d in designs]
    assert fresh[0] == json.dumps(simulate(ocfg, designs[0])[0].as_row())
    jumper = Jumper(ocfg)
    try:
        forward = [json.dumps(jumper.run(d)[0].as_row()) for d in designs]
        backward = [json.dumps(jumper.run(d)[0].as_row()) for d in reversed(designs)]
    finally:
        jumper.close()
    assert forward == fresh
    assert backward[::-1] == fresh


def test_deterministic_across_processes():
    """A fresh interpreter (importing ODE afresh, via Debian's dist-packages if need be) gives the same row."""
    code = ("import json; from tests.conftest import jump_config; from pipeline.jump import simulate; "
            "print(json.dumps(simulate(jump_config('sim=ode'))[0].as_row()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == json.dumps(simulate(jump_config("sim=ode"))[0].as_row())
