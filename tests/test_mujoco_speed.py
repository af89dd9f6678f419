"""MuJoCo's speed levers leave results bit-identical, and `mujoco.batch.Batch` keeps its
documented promise (bit-identical to a serial loop over one MjData per simulation, at any thread
count, with per-simulation model fields) on this robot."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from numpy.testing import assert_array_equal

mujoco = pytest.importorskip("mujoco")
batch = pytest.importorskip("mujoco.batch")

from pipeline.model.design import design_points  # noqa: E402
from pipeline.sim.engine.mujoco_engine import MuJoCoEngine, set_profiler  # noqa: E402
from pipeline.sim.jumper import Jumper  # noqa: E402
from pipeline.sim.spec import run_spec  # noqa: E402
from tests.conftest import jump_config, jump_spec  # noqa: E402
from tests.test_jump import CLUSTERS, grid_sample  # noqa: E402

STEPS = 150  # push-off (contacts, stops) and the start of the flight


def _designs():
    return [*CLUSTERS.values(), *grid_sample(4, seed=7)]


def _setup():
    """The native engine of the defaults, and per design its pulley sites, tension sequence (on for 40
    steps, then off) and the crouch."""
    jumper = Jumper(jump_spec("sim=mujoco"))
    eng, m = jumper.engine, jumper.engine.model
    sites = []
    for d in _designs():
        p1a, p2a = design_points(d)
        eng._move_sites(m, {1: p1a, 2: p2a})
        sites.append(m.site_pos.copy())
    ctrl = np.zeros((len(sites), STEPS, m.nu))
    ctrl[:, :40, 0] = -jumper.spec.tension * np.linspace(0.8, 1.2, len(sites))[:, None]
    ctrl[:, :, 1:] = jumper.robot.crouch
    return jumper, np.array(sites), ctrl


def _serial(m, q0, ctrl, edit=lambda model, i: None):
    """qpos, qvel after every step: one MjData per simulation, mj_step in a Python loop."""
    qpos, qvel = np.empty(ctrl.shape[:2] + (m.nq,)), np.empty(ctrl.shape[:2] + (m.nv,))
    for i in range(len(ctrl)):
        model = copy.copy(m)
        edit(model, i)
        data = mujoco.MjData(model)
        data.qpos[:] = q0
        for s in range(ctrl.shape[1]):
            data.ctrl[:] = ctrl[i, s]
            mujoco.mj_step(model, data)
            qpos[i, s], qvel[i, s] = data.qpos, data.qvel
    return qpos, qvel


@pytest.mark.parametrize("nthread", [1, 2])
def test_batch_equals_serial_loop(nthread):
    jumper, sites, ctrl = _setup()
    m, q0 = jumper.engine.model, jumper.robot.crouch_pose()

    def pulleys(model, i):
        model.site_pos[:] = sites[i]

    expected = _serial(m, q0, ctrl, pulleys)
    b = batch.Batch(m, len(ctrl), nthread=nthread)
    b.expand("site_pos")[:] = sites
    b.bind("qpos")[:] = q0
    rec = b.rollout(STEPS, ctrl, control_spec=int(mujoco.mjtState.mjSTATE_CTRL), record=("qpos", "qvel"))
    assert_array_equal(rec["qpos"], expected[0])
    assert_array_equal(rec["qvel"], expected[1])
    # step(ids, nstep) on a subset, one step at a time, gives the same rows
    b2 = batch.Batch(m, len(ctrl), nthread=nthread)
    b2.expand("site_pos")[:] = sites
    b2.bind("qpos")[:] = q0
    ids = np.arange(0, len(ctrl), 2)
    for s in range(STEPS):
        b2.bind("ctrl")[ids] = ctrl[ids, s]
        b2.step(ids, 1)
    assert_array_equal(b2.bind("qpos")[ids], expected[0][ids, -1])
    assert_array_equal(b2.bind("qpos")[1], np.asarray(q0))  # not listed: not stepped


def test_batch_equals_the_engines_rollout():
    """The pipeline's path (`MuJoCoWireEngine.rollout`, one model copy per slot through mujoco.rollout)
    and a Batch with per-simulation site positions give the same states."""
    jumper, sites, ctrl = _setup()
    eng, q0 = jumper.engine, jumper.robot.crouch_pose()
    slots = list(range(len(ctrl)))
    for i, d in enumerate(_designs()):
        eng.load(i, jumper.spec.with_design(d))  # the design's pulleys (and the defaults' friction, wire ends)
        eng.start(q0, slot=i)
    block = eng.rollout(slots, -ctrl[:, :, 0])
    b = batch.Batch(eng.model, len(ctrl), nthread=2)
    b.expand("site_pos")[:] = sites
    b.bind("qpos")[:] = q0
    rec = b.rollout(STEPS, ctrl, control_spec=int(mujoco.mjtState.mjSTATE_CTRL),
                    record=("qpos", "qvel", "ten_length", "qfrc_actuator", "sensordata"))
    assert_array_equal(rec["qpos"], block.q)
    assert_array_equal(rec["qvel"], block.qd)
    assert_array_equal(rec["ten_length"][:, :, 0], block.wire_length)  # the sensors are recordable fields
    assert_array_equal(rec["qfrc_actuator"][:, :, 3:], rec["sensordata"][:, :, 1:4])


def test_batch_per_simulation_fields():
    """Friction, timestep and masses (with set_const) per simulation, as a serial loop on edited models."""
    jumper, sites, ctrl = _setup()
    m, q0 = jumper.engine.model, jumper.robot.crouch_pose()
    n = len(ctrl)
    friction = np.linspace(0.6, 1.0, n)
    timestep = np.linspace(0.8e-3, 1.2e-3, n)
    scale = np.linspace(0.9, 1.1, n)

    def edit(model, i):
        model.site_pos[:] = sites[i]
        model.geom_friction[:, 0] = friction[i]
        model.pair_friction[:, :2] = friction[i]
        model.opt.timestep = timestep[i]
        model.body_mass[1:] = m.body_mass[1:] * scale[i]
        mujoco.mj_setConst(model, mujoco.MjData(model))

    expected = _serial(m, q0, ctrl, edit)
    b = batch.Batch(m, n, nthread=2)
    b.expand("site_pos")[:] = sites
    b.expand("geom_friction")[:, :, 0] = friction[:, None]
    b.expand("pair_friction")[:, :, :2] = friction[:, None, None]
    b.expand("opt.timestep")[:] = timestep
    b.expand("body_mass")[:, 1:] = m.body_mass[1:] * scale[:, None]
    b.set_const()
    b.bind("qpos")[:] = q0
    rec = b.rollout(STEPS, ctrl, control_spec=int(mujoco.mjtState.mjSTATE_CTRL), record=("qpos", "qvel"))
    assert_array_equal(rec["qpos"], expected[0])
    assert_array_equal(rec["qvel"], expected[1])


def _rows(*overrides):
    jumper = Jumper(jump_spec("sim=mujoco", *overrides))
    rows = [o.as_row() for o, _ in jumper.run_many(_designs())]
    jumper.close()
    return rows


def test_speed_settings_are_bit_identical():
    """ground_pairs, the disabled stages and the profiler change no outcome field (the reference test
    holds the defaults to the fixtures; this holds the old settings to the new)."""
    old = _rows("sim.mujoco.ground_pairs=false", "sim.mujoco.disable=[]", "sim.mujoco.profiler=true")
    assert _rows() == old
    set_profiler(False)


def test_ground_pairs_report_the_same_contacts():
    """The Python-torque path reads MuJoCo's contacts (also beyond the detection margin it widens)."""
    for tolerance in (0.0005, 0.002):
        seen = []
        for pairs in ("true", "false"):
            cfg = jump_config("sim=mujoco", f"sim.mujoco.ground_pairs={pairs}")
            eng = MuJoCoEngine(run_spec(cfg).physics)
            q = list(eng.robot.crouch_pose())
            out = []
            for dz in (0.0, 0.0004, 0.0015, -0.0002):
                eng.reset(tuple(q[:1] + [q[1] + dz] + q[2:]))
                c = eng.contacts(tolerance)
                out.append((c.foot, c.body, c.depth, eng.data.ncon, eng.data.contact.dist[:eng.data.ncon].tolist()))
            seen.append(out)
        assert seen[0] == seen[1]


def test_profiler_off_and_on():
    cfg = jump_config("sim=mujoco")
    eng = MuJoCoEngine(run_spec(cfg).physics)
    data = mujoco.MjData(eng.model)  # created after the switch: stays off
    mujoco.mj_step(eng.model, data)
    assert data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration == 0.0
    set_profiler(True)
    mujoco.mj_step(eng.model, data)
    assert data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration > 0.0
    set_profiler(False)
