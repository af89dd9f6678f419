"""What every engine must do alike, run for pybullet, MuJoCo, ODE and Drake: kinematics, kinetic energy and one
step's dynamics against the numpy model, reset/read, contacts, standing, joint stops, the energy audit
and determinism. Engine-specific checks stay in tests/test_engine_{mujoco,ode}.py. MuJoCo is optional
(skipped when missing); ODE's bindings are required (CI installs Debian's python3-pyode): not skipped."""

from __future__ import annotations

import json
import math
import random
import re
import subprocess
import sys

import numpy as np
import pytest

from pipeline.config import ENGINES as REGISTRY
from pipeline.config import ConfigError, DesignConfig, validate
from pipeline.sim.engine import torque_engine
from pipeline.sim.engine.pybullet_engine import pb
from pipeline.sim.jumper import Jumper, simulate
from pipeline.sim.libraries import library_problem
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config, jump_spec
from tests.test_jump import CLUSTERS

ENGINES = list(REGISTRY)  # every registered engine gets every test here

# Per-engine bounds where the physics differs (degrees; an engine not listed gets the widest);
# measured values in the comments.
STOP_OVERSHOOT = {  # max over the four cluster jumps of the deepest pass beyond a joint stop
    "pybullet": 2.0,  # 1.32 (cluster 2)
    "mujoco": 2.0,  # 1.06 (cluster 4)
    # ODE catches a stop only once passed, so a joint hitting it at rate w overshoots by up to w dt for one
    # step: cluster 2's hip hits the straight stop at 47 rad/s, 2.05 deg at 1 ms (0.54 deg at 0.5 ms).
    # Then the stop's ERP pushes it back within a few steps.
    "ode": 2.5,
    "drake": 0.01,  # 0.0006 (cluster 3): SAP's joint limits are near-rigid constraints
}
FIRST_STEPS = {  # the crouch on its stops over the first two steps, before anything moves fast
    "pybullet": 0.01,  # 0
    # MuJoCo's limits are soft (solref 2 dt, solimp 0.99): the wire presses the crouch 0.016-0.024 deg in
    "mujoco": 0.05,
    "ode": 0.01,  # -1e-14: sim.ode.stop_margin makes the stops hold the crouch from the first step
    "drake": 0.01,  # 1e-4
}
ROUND_TRIP = {"pybullet": 1e-15, "mujoco": 1e-15, "ode": 1e-14, "drake": 1e-15}  # reset(q) then read() [m, rad]


@pytest.fixture(scope="module", params=ENGINES)
def name(request):
    problem = library_problem(request.param)
    if problem is not None:
        pytest.skip(problem)
    return request.param


@pytest.fixture(scope="module")
def ecfg(name):
    return jump_config(f"sim={name}")


def _opened(cfg):
    eng = torque_engine(run_spec(cfg).physics)
    yield eng
    eng.close()


@pytest.fixture(scope="module")
def engine(ecfg):
    yield from _opened(ecfg)


def engine_fixture(name: str):
    """The `engine` fixture of an engine-specific test file: one sim=<name> engine for the module."""

    @pytest.fixture(scope="module", name="engine")
    def one_engine():
        yield from _opened(jump_config(f"sim={name}"))

    return one_engine


def _random_state(robot, rng, inside_stops=False):
    if inside_stops:
        theta = [rng.uniform(lo + 0.1, hi - 0.1) for lo, hi in zip(robot.stop_lower, robot.stop_upper, strict=True)]
    else:
        theta = [rng.uniform(-3.0, 3.0) for _ in range(3)]  # ODE reads hinge angles in (-pi, pi]
    q = (rng.uniform(-1, 1), rng.uniform(0.5, 1.5), rng.uniform(-math.pi, math.pi), *theta)
    return q, tuple(rng.uniform(-10, 10) for _ in range(6))


def _place(engine, name, q, qd):
    """Put the robot at q moving with qd, by each engine's own means."""
    if name == "pybullet":
        engine.reset(q)
        for j in range(6):
            pb.resetJointState(engine.body, j, q[j], qd[j], physicsClientId=engine.client)
    elif name == "mujoco":
        engine.reset(q)
        engine.data.qvel[:] = qd
    else:
        engine.set_state(q, qd)


def _coms_and_kinetic_energy(engine, name, q, qd):
    """World (x, z) of every link's centre of mass and the kinetic energy [J], as the engine has them:
    Bullet's link states with Bullet's masses and inertias, MuJoCo's kinematics and mass matrix, ODE's and
    Drake's bodies."""
    if name == "mujoco":
        return engine.link_coms(q), engine.kinetic_energy(q, qd)
    if name in ("ode", "drake"):
        return engine.link_coms(), engine.kinetic_energy()
    coms, kinetic, c = [], 0.0, engine.client
    for k in range(len(engine.robot.links)):
        link = 2 + k  # after slider x, slider z
        state = pb.getLinkState(engine.body, link, computeLinkVelocity=1, computeForwardKinematics=1,
                                physicsClientId=c)
        mass, _, inertia = pb.getDynamicsInfo(engine.body, link, physicsClientId=c)[:3]
        coms.append((state[0][0], state[0][2]))
        v, w = state[6], state[7]  # in-plane motion: w is along y, a principal axis of every link
        kinetic += 0.5 * mass * sum(x * x for x in v) + 0.5 * sum(i * x * x for i, x in zip(inertia, w, strict=True))
    return coms, kinetic


def test_kinematics_and_kinetic_energy_match_robot_model(engine, name, ecfg):
    """Link CoMs, q and qd read back (ODE's hinge angles and rates: the sign mapping) and the kinetic energy
    with the engine's own masses and inertias, against `Robot`, for random states."""
    robot, rng = engine.robot, random.Random(7)
    for _ in range(20):
        q, qd = _random_state(robot, rng)
        _place(engine, name, q, qd)
        got_q, got_qd = engine.read()
        assert got_q == pytest.approx(q, abs=1e-12)
        assert got_qd == pytest.approx(qd, abs=1e-12)
        coms, kinetic = _coms_and_kinetic_energy(engine, name, q, qd)
        for k, (got, link) in enumerate(zip(coms, robot.links, strict=True)):
            assert math.dist(got, robot.world_point(q, k, link.com)) < 1e-12
        assert kinetic == pytest.approx(robot.mechanical_energy(q, qd, ecfg.sim.gravity)[0], rel=1e-9)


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


def test_joint_torques_give_the_numpy_accelerations(engine, name, ecfg):
    """From rest in the air, one step of joint torques tau: qd = dt M(q)^-1 (tau + gravity) (the torques'
    sign, the joints' zero and the engine's dynamics against the numpy model)."""
    robot, rng, sim = engine.robot, random.Random(3), ecfg.sim
    for _ in range(5):
        q, _ = _random_state(robot, rng, inside_stops=True)
        tau = tuple(rng.uniform(-0.05, 0.05) for _ in range(3))
        engine.reset(q)
        engine.step(tau)
        _, qd = engine.read()
        m, grav = _mass_matrix_and_gravity(robot, q, sim.gravity)
        if name == "pybullet":  # Bullet's two sliders weigh sim.slider_mass each (1e-5 of the robot)
            m[0, 0] += 2 * sim.slider_mass  # slider x carries slider z
            m[1, 1] += sim.slider_mass
            grav[1] -= sim.slider_mass * sim.gravity
        want = sim.dt * np.linalg.solve(m, grav + np.array([0.0, 0.0, 0.0, *tau]))
        np.testing.assert_allclose(qd, want, rtol=1e-5, atol=1e-9)


def test_reset_and_read_round_trip(engine, name):
    q0 = engine.robot.crouch_pose()
    engine.reset(q0)
    q, qd = engine.read()
    assert q == pytest.approx(q0, abs=ROUND_TRIP.get(name, max(ROUND_TRIP.values()))) and qd == (0.0,) * 6


def _contacts(engine, name, tolerance):
    if name == "pybullet":  # Bullet finds contacts inside stepSimulation; after a reset, run that stage alone
        pb.performCollisionDetection(physicsClientId=engine.client)
    return engine.contacts(tolerance)


@pytest.mark.parametrize(("lift", "tol", "foot"), [(0.0, 0.0005, True), (0.0004, 0.0005, True),
                                                   (0.0006, 0.0005, False), (0.0008, 0.001, True),
                                                   (0.0011, 0.001, False), (0.003, 0.005, True),
                                                   (0.0055, 0.005, False)])
def test_contacts_foot_and_tolerance(engine, name, lift, tol, foot):
    """The crouched foot `lift` above the ground, counted as on it within `tol` (beyond the ~0.65 mm within
    which Bullet's manifolds hold points too)."""
    q0 = engine.robot.crouch_pose()
    engine.reset((q0[0], q0[1] + lift, *q0[2:]))
    c = _contacts(engine, name, tol)
    assert (c.foot, c.body) == (foot, False)
    assert c.depth == pytest.approx(0.0, abs=1e-12)


def test_contacts_body_and_depth(engine, name):
    """Upside down, the trunk's tip 0.2 mm into the ground: a body contact, not a foot contact."""
    robot = engine.robot
    q = (0.0, 0.0, math.pi, 0.0, 0.0, 0.0)
    tip = min(robot.world_point(q, 0, (dx, 0.0))[1] for dx in (-0.005, 0.005))
    engine.reset((0.0, -tip - 0.0002, math.pi, 0.0, 0.0, 0.0))
    c = _contacts(engine, name, 0.0005)
    assert (c.foot, c.body) == (False, True)
    assert c.depth == pytest.approx(0.0002, rel=1e-9)


def _com(robot, q):
    pts = [robot.world_point(tuple(q), k, link.com) for k, link in enumerate(robot.links)]
    return np.array([sum(link.mass * p[i] for link, p in zip(robot.links, pts, strict=True)) for i in (0, 1)]
                    ) / robot.mass


def test_stands_still_in_the_crouch_without_tension(name):
    """T = 0: gravity presses every joint into its crouch stop and the foot onto the ground for 1 s."""
    cfg = jump_config(f"sim={name}", "actuator.tension=0", "sim.early_stop=false", "sim.max_time=1.0")
    jumper = Jumper(run_spec(cfg))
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
def test_joint_stops_hold(cluster, name, ecfg):
    """The wire drives the joints into their stops at the start and the leg slams into the straight
    stops at push-off: no recorded angle passes a stop by more than STOP_OVERSHOOT, and only briefly."""
    jumper = Jumper(run_spec(ecfg))
    try:
        outcome, traj = jumper.run(CLUSTERS[cluster], record=True)
    finally:
        jumper.close()
    robot = jumper.robot
    theta = np.asarray(traj.q)[:, 3:]
    beyond = np.degrees(np.maximum(theta - np.asarray(robot.stop_upper), np.asarray(robot.stop_lower) - theta))
    assert outcome.lifted_off
    assert beyond.max() < STOP_OVERSHOOT.get(name, max(STOP_OVERSHOOT.values()))
    assert (beyond.max(axis=1) > 0.5).sum() <= 5  # [steps]
    assert beyond[:2].max() < FIRST_STEPS.get(name, max(FIRST_STEPS.values()))


def test_energy_audit_at_small_dt(name):
    outcome, _ = simulate(jump_spec(f"sim={name}", "sim.dt=0.0001").with_design(CLUSTERS[1]))
    assert outcome.lifted_off and outcome.wire_work > 0.2  # [J] ~ T x 30 mm
    assert outcome.energy_excess <= 0.02 * outcome.wire_work
    # the applied wire torques' work converges to T x shortening (the engine moves the joints the
    # loop commands; ~7 % apart at 1 ms from the zero-order hold)
    assert outcome.tendon_work == pytest.approx(outcome.wire_work, rel=0.02)


def test_deterministic_and_history_free(ecfg):
    designs = [CLUSTERS[1], CLUSTERS[4], DesignConfig(6.0, -110.0, 3.0, -230.0), CLUSTERS[2],
               DesignConfig(15.0, -125.0, -15.0, -238.75)]  # the last never lifts off: 0.5 s on the ground
    fresh = [json.dumps(simulate(run_spec(ecfg, d))[0].as_row()) for d in designs]
    assert json.loads(fresh[-1])["category"] == "no_liftoff"
    assert fresh[0] == json.dumps(simulate(run_spec(ecfg, designs[0]))[0].as_row())
    jumper = Jumper(run_spec(ecfg))
    try:
        forward = [json.dumps(jumper.run(d)[0].as_row()) for d in designs]
        backward = [json.dumps(jumper.run(d)[0].as_row()) for d in reversed(designs)]
    finally:
        jumper.close()
    assert forward == fresh
    assert backward[::-1] == fresh


def test_deterministic_across_processes(name, ecfg):
    """A fresh interpreter (importing the engine afresh; ODE via Debian's dist-packages if need be) gives
    the same row."""
    code = ("import json; from tests.conftest import jump_config; from pipeline.sim.jumper import simulate; "
            "from pipeline.sim.spec import run_spec; "
            f"print(json.dumps(simulate(run_spec(jump_config('sim={name}')))[0].as_row()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == json.dumps(simulate(run_spec(ecfg))[0].as_row())


@pytest.mark.slow  # a sweep as a process in two workers
def test_no_engine_prints_a_banner(tmp_path):
    """pybullet prints its build banner from C (to stderr, once per process): a sweep in two worker processes,
    which also runs the paper's means in every engine, prints none of it."""
    result = subprocess.run(
        [sys.executable, "-m", "pipeline", "grid=smoke", "grid.step=30", "robust=off", "replay.enabled=false",
         "executor.n_jobs=2", "chunk_size=8", f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'run'}"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "build time" not in result.stdout + result.stderr


BAD_SETTINGS = [("ode", o) for o in ("sim.ode.erp=0", "sim.ode.contact_erp=1.5", "sim.ode.cfm=-1e-9",
                                     "sim.ode.max_contacts=0", "sim.ode.stop_margin=0.1")] + [
    ("drake", o) for o in ("sim.drake.solver=pgs", "sim.drake.contact=soft", "sim.drake.stiffness=0",
                           "sim.drake.relaxation_time=-1", "sim.drake.dissipation=-1")]


@pytest.mark.parametrize(("engine", "override"), BAD_SETTINGS, ids=[o for _, o in BAD_SETTINGS])
def test_bad_engine_settings_are_rejected(engine, override):
    """Before any work: the config's validation names the key (the engine never sees the value)."""
    with pytest.raises(ConfigError, match=re.escape(override.split("=")[0] + "=")):
        validate(jump_config(f"sim={engine}", override))
