"""Wasted steps of the native MuJoCo loop and loop changes: the block length, re-running a block from
its start instead of from the step whose tension was wrong, more slots, another batching API.

`pipeline.sim.native.step_native` simulates up to 32 designs side by side in blocks of BLOCK steps; each
block's tension is planned (on while the foot has stayed down), and a design whose plan turns out
wrong (its lift-off falls inside the block) re-runs the block from the first wrong step s (restored
to the state the first run reached before s; the states before s are those of the first run, so the
result is the same). A run's last block also goes on past its stop. Variants: BLOCK in BLOCKS x re-run
"from s" (the pipeline's) or "block" (the whole block again from its start, as before:
`advance_from_block_start` replaces `native._advance` for the variant), 100 slots instead of 32, and
the engine's protocol on `mujoco.batch.Batch` (`BatchEngine`: one model, sensors off, fields
recorded). For each: CPU time per design (process time, all designs in one `run_many` call),
simulated / kept steps, and whether every outcome equals the pipeline's. The custom engines reach
the Jumper through `native_jumper`.

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_loop.py [n_designs] [rounds]
"""

from __future__ import annotations

import copy
import math
import sys
import time

import mujoco
import numpy as np
from mujoco import batch

import pipeline.sim.native as native
from pipeline.model.robot import Placement, joint_torque
from pipeline.sim.engine import WireBlock
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.jumper import NATIVE_SLOTS, Jumper
from pipeline.sim.rules import Derived
from pipeline.sim.spec import RunSpec, run_spec
from tests.conftest import jump_config
from tests.test_jump import grid_sample

CTRL = int(mujoco.mjtState.mjSTATE_CTRL)
BLOCKS = (16, 24, 32, 48, 64, 96)
SLOTS = (NATIVE_SLOTS, 100)  # designs side by side (pipeline/sim/jumper.py: NATIVE_SLOTS = 32)


class CountingEngine(MuJoCoWireEngine):
    """The native engine, counting simulated steps and the CPU time inside `mujoco.rollout`."""

    simulated = 0
    inside = 0.0

    def rollout(self, slots, tensions):
        m, (k, n) = self.model, tensions.shape
        self.simulated += k * n
        ctrl = np.empty((k, n, m.nu))
        ctrl[:, :, 0], ctrl[:, :, 1:] = -tensions, self._crouch
        state = np.empty((k, n, self._begin.shape[1]))
        sensors = np.empty((k, n, m.nsensordata))
        begin = self._begin[slots]
        t = time.process_time()
        self._pool.rollout([self._models[s] for s in slots], [self.data], begin, ctrl,
                           control_spec=mujoco.mjtState.mjSTATE_CTRL.value, skip_checks=True, nstep=n,
                           initial_warmstart=None, state=state, sensordata=sensors)
        self.inside += time.process_time() - t
        self._begin[slots] = state[:, -1]
        nq = m.nq
        q, qd = state[:, :, 1:1 + nq], state[:, :, 1 + nq:]
        theta = np.concatenate((begin[:, None, 4:1 + nq], q[:, :-1, 3:]), axis=1)
        rate = np.concatenate((begin[:, None, 4 + nq:], qd[:, :-1, 3:]), axis=1)
        pd = joint_torque(0.0, self.robot.kp, self.robot.kd, self._crouch, theta, rate)
        return WireBlock(q, qd, sensors[:, :, 0], sensors[:, :, 1:4] - pd, state)


class BatchEngine(CountingEngine):
    """The same protocol on `mujoco.batch.Batch`: one model with site_pos per simulation (no model copy
    per slot), sensors off, the wire length and actuator forces recorded as MjData fields instead."""

    def __init__(self, physics, capacity):
        super().__init__(physics, capacity)
        model = copy.copy(self.model)
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
        self.batch = batch.Batch(model, capacity, nthread=1)
        self._site_pos = self.batch.expand("site_pos")
        self._site_pos[:] = model.site_pos
        self._record = (mujoco.mjtState.mjSTATE_FULLPHYSICS, "ten_length", "qfrc_actuator")
        self._bound = [self.batch.bind(f) for f in ("time", "qpos", "qvel")]

    def load(self, slot: int, spec: RunSpec) -> None:
        if spec.physics.friction != self.sim.friction:  # would need geom_friction, pair_friction expanded
            raise NotImplementedError("BatchEngine: per-run friction")
        for i, p in enumerate((spec.p0a, spec.p1a, spec.p2a, spec.p3a)):
            origin = self._site_origins[i]
            self._site_pos[slot, self.sites[i]] = (p[0] - origin[0], 0.0, p[1] - origin[1])

    def rollout(self, slots, tensions):
        m, (k, n) = self.model, tensions.shape
        self.simulated += k * n
        nq = m.nq
        ctrl = np.empty((k, n, m.nu))
        ctrl[:, :, 0], ctrl[:, :, 1:] = -tensions, self._crouch
        begin = self._begin[slots]
        time_, qpos, qvel = self._bound
        time_[slots], qpos[slots], qvel[slots] = begin[:, 0], begin[:, 1:1 + nq], begin[:, 1 + nq:]
        t = time.process_time()
        rec = self.batch.rollout(n, ctrl, control_spec=CTRL, record=self._record, ids=np.asarray(slots))
        self.inside += time.process_time() - t
        state = rec[mujoco.mjtState.mjSTATE_FULLPHYSICS]
        self._begin[slots] = state[:, -1]
        q, qd = state[:, :, 1:1 + nq], state[:, :, 1 + nq:]
        theta = np.concatenate((begin[:, None, 4:1 + nq], q[:, :-1, 3:]), axis=1)
        rate = np.concatenate((begin[:, None, 4 + nq:], qd[:, :-1, 3:]), axis=1)
        pd = joint_torque(0.0, self.robot.kp, self.robot.kd, self._crouch, theta, rate)
        return WireBlock(q, qd, rec["ten_length"][:, :, 0], rec["qfrc_actuator"][:, :, 3:] - pd, state)


def advance_from_block_start(engine, slots, runs, logs, lengths0, steps):
    """`pipeline.sim.native._advance` as it was before re-runs started at the first wrong step: a
    run whose plan was wrong re-runs the whole block from its start (a copy, for comparison)."""
    robot, rules = runs[0].spec.robot, runs[0].rules  # shared by every run of the call
    tol = rules.tolerance
    tension = np.array([run.spec.tension for run in runs])[:, None]
    stroke = np.array([run.spec.stroke for run in runs])[:, None]
    stance = np.array([log.stance() for log in logs])
    length0 = np.array(lengths0)[:, None]
    k = len(slots)
    plan = np.where(stance[:, None], tension, 0.0).repeat(steps, axis=1)
    start = engine.checkpoint(slots)
    q = np.empty((k, steps, 6))
    qd = np.empty((k, steps, 6))
    length = np.empty((k, steps))
    torque = np.empty((k, steps, 3))
    foot_low = np.empty((k, steps))
    body_low = np.empty((k, steps))
    rot = np.empty((k, steps, 4), dtype=complex)
    shift = np.empty((k, steps, 4), dtype=complex)
    rows = np.arange(k)
    while len(rows):
        block = engine.rollout([slots[r] for r in rows], plan[rows])
        q[rows], qd[rows], length[rows], torque[rows] = block[:4]
        place = robot.place(block.q.reshape(-1, 6))
        rot[rows], shift[rows] = (v.reshape(len(rows), steps, 4) for v in place)
        lows = robot.clearances(place)
        foot_low[rows], body_low[rows] = (low.reshape(len(rows), steps) for low in lows)
        # step s's tension is decided at the state it starts from: foot down in states 1..s, within stroke
        foot = foot_low[rows] <= tol
        on_ground = np.concatenate((np.ones((len(rows), 1), bool), np.logical_and.accumulate(foot[:, :-1], 1)), 1)
        wanted = np.where(stance[rows, None] & on_ground & (length0[rows] - length[rows] < stroke[rows]),
                          tension[rows], 0.0)
        differ = wanted != plan[rows]
        wrong = np.flatnonzero(differ.any(axis=1))
        for j in wrong:
            s = int(np.argmax(differ[j]))
            plan[rows[j], s:] = wanted[j, s]
        rows = rows[wrong]
        engine.restore([slots[r] for r in rows], start[rows])
    theta0 = np.array([log.q[log.n, 3:] for log in logs])
    turn = np.diff(np.concatenate((theta0[:, None], q[:, :, 3:]), axis=1), axis=1)
    # a running sum from each slot's work so far, so the rounding does not depend on block boundaries
    done = np.array([log.work[log.n] for log in logs])
    work = np.cumsum(np.concatenate((done[:, None], (torque * turn).sum(axis=2)), axis=1), axis=1)[:, 1:]
    foot, body = foot_low <= tol, body_low <= tol
    depth = np.maximum(0.0, -np.minimum(foot_low, body_low))
    derived = rules.derive(q, qd, depth, Placement(rot.reshape(-1, 4), shift.reshape(-1, 4)))
    first = np.array([log.n + 1 for log in logs])
    liftoff = np.where(stance & ~foot.all(axis=1), first + np.argmin(foot, axis=1),
                       [-1 if log.liftoff is None else log.liftoff for log in logs])
    for r, log in enumerate(logs):
        log.write(q[r], qd[r], foot[r], body[r], depth[r], work[r], plan[r],
                  Derived(*(column[r] for column in derived)))
        log.liftoff = None if liftoff[r] < 0 else int(liftoff[r])
    return rules.may_stop_rows(foot, body, derived.unstable, first, liftoff, first + steps - 1)


def native_jumper(cfg, engine) -> Jumper:
    """A Jumper whose native runs step on `engine` (a custom `NativeWireEngine`). `Jumper(cfg, engine=)`
    takes only a TorqueEngine (and forces the Python loop), so the engine is installed as the one the
    Jumper would otherwise build lazily for the configuration's Physics (a benchmark-only shortcut
    through `Jumper._native`; runs whose Physics differ would replace it)."""
    jumper = Jumper(cfg)
    jumper._native = (jumper.spec.physics.engine_key(), engine)
    assert jumper.engine is engine
    return jumper


def same(rows, reference) -> bool:
    pairs = (zip(row.values(), ref.values(), strict=True) for row, ref in zip(rows, reference, strict=True))
    return all(a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)) for p in pairs for a, b in p)


def run(jumpers: dict, designs, block: int, rerun: str, slots: int = NATIVE_SLOTS, engine: str = "rollout"):
    original_block, original = native.BLOCK, native._advance  # step_native reads both at call time
    native.BLOCK = block
    native._advance = advance_from_block_start if rerun == "block" else original
    jumper = jumpers[slots, engine]
    try:
        jumper.engine.simulated = 0
        t = time.process_time()
        results = jumper.run_many(designs)
        return time.process_time() - t, jumper.engine.simulated, [o.as_row() for o, _ in results]
    finally:
        native.BLOCK, native._advance = original_block, original


def main(n: int, rounds: int) -> None:
    designs = grid_sample(n, seed=99)
    cfg = jump_config("sim=mujoco")
    physics = run_spec(cfg).physics
    jumpers = {(k, "rollout"): native_jumper(cfg, CountingEngine(physics, k)) for k in SLOTS}
    jumpers[NATIVE_SLOTS, "Batch"] = native_jumper(cfg, BatchEngine(physics, NATIVE_SLOTS))
    _, _, reference = run(jumpers, designs, native.BLOCK, "from s")
    kept = sum(row["steps"] for row in reference)
    variants = [(b, r, NATIVE_SLOTS) for r in ("from s", "block") for b in BLOCKS]
    variants += [(b, r, k) for k in SLOTS[1:] for b, r in ((48, "from s"), (48, "block"), (96, "from s"))]
    variants += [(48, r, NATIVE_SLOTS, "Batch") for r in ("from s", "block")]
    cost = {v: [] for v in variants}
    simulated, agree = {}, {}
    for _ in range(rounds):
        for v in variants:
            seconds, simulated[v], rows = run(jumpers, designs, *v)
            cost[v].append(seconds / n * 1e3)
            agree[v] = same(rows, reference)
    base = np.array(cost[48, "from s", NATIVE_SLOTS])
    print(f"{n} designs in one run_many call, {kept / n:.0f} kept steps per design, {rounds} rounds")
    print(f"{'block':>5s} {'re-run':>7s} {'slots':>5s} {'engine':>7s} {'ms/design':>9s} {'vs now':>7s} "
          f"{'simulated/kept':>14s} {'same outcomes':>13s}")
    for v in variants:
        engine = v[3] if len(v) > 3 else "rollout"
        print(f"{v[0]:5d} {v[1]:>7s} {v[2]:5d} {engine:>7s} {np.median(cost[v]):9.3f} "
              f"{np.median(np.array(cost[v]) / base):7.3f} {simulated[v] / kept:14.3f} {str(agree[v]):>13s}")

if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300, int(sys.argv[2]) if len(sys.argv) > 2 else 3)
