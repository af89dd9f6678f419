"""Wasted steps of the native MuJoCo loop and loop changes: the block length, more slots, another
batching API.

`pipeline.sim.native.step_native` simulates up to 32 designs side by side in blocks of BLOCK steps; each
block's tension is planned (on while the foot has stayed down), and a design whose plan turns out
wrong (its lift-off falls inside the block) re-runs the block from the first wrong step s (restored
to the state the first run reached before s; the states before s are those of the first run, so the
result is the same). A run's last block also goes on past its stop. Variants: BLOCK in BLOCKS, 100
slots instead of 32, and the engine's protocol on `mujoco.batch.Batch` (`BatchEngine`: one model, sensors off, fields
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
from pipeline.model.robot import joint_torque
from pipeline.sim.engine import WireBlock
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.jumper import NATIVE_SLOTS, Jumper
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

    def _simulate(self, slots, begin, ctrl, state, sensors):
        self.simulated += ctrl.shape[0] * ctrl.shape[1]
        t = time.process_time()
        super()._simulate(slots, begin, ctrl, state, sensors)
        self.inside += time.process_time() - t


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

    def rollout(self, slots, tensions, torques=None):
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


def native_jumper(cfg, engine) -> Jumper:
    """A Jumper whose native runs step on `engine` (a custom `NativeWireEngine`). `Jumper(cfg, engine=)`
    takes only a TorqueEngine (and forces the Python loop), so the engine is installed as the one the
    Jumper would otherwise build lazily for the configuration's Physics (a benchmark-only shortcut
    through `Jumper._engines`; runs whose Physics differ would get an engine of their own)."""
    jumper = Jumper(cfg)
    jumper._engines = [((True, jumper.spec.physics.engine_key()), engine)]
    assert jumper.engine is engine
    return jumper


def same(rows, reference) -> bool:
    pairs = (zip(row.values(), ref.values(), strict=True) for row, ref in zip(rows, reference, strict=True))
    return all(a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)) for p in pairs for a, b in p)


def run(jumpers: dict, designs, block: int, slots: int = NATIVE_SLOTS, engine: str = "rollout"):
    original_block = native.BLOCK  # step_native reads it at call time
    native.BLOCK = block
    jumper = jumpers[slots, engine]
    try:
        jumper.engine.simulated = 0
        t = time.process_time()
        results = jumper.run_many(designs)
        return time.process_time() - t, jumper.engine.simulated, [o.as_row() for o, _ in results]
    finally:
        native.BLOCK = original_block


def main(n: int, rounds: int) -> None:
    designs = grid_sample(n, seed=99)
    cfg = jump_config("sim=mujoco")
    physics = run_spec(cfg).physics
    jumpers = {(k, "rollout"): native_jumper(cfg, CountingEngine(physics, k)) for k in SLOTS}
    jumpers[NATIVE_SLOTS, "Batch"] = native_jumper(cfg, BatchEngine(physics, NATIVE_SLOTS))
    _, _, reference = run(jumpers, designs, native.BLOCK)
    kept = sum(row["steps"] for row in reference)
    variants = [(b, NATIVE_SLOTS) for b in BLOCKS]
    variants += [(b, k) for k in SLOTS[1:] for b in (48, 96)]
    variants += [(48, NATIVE_SLOTS, "Batch")]
    cost = {v: [] for v in variants}
    simulated, agree = {}, {}
    for _ in range(rounds):
        for v in variants:
            seconds, simulated[v], rows = run(jumpers, designs, *v)
            cost[v].append(seconds / n * 1e3)
            agree[v] = same(rows, reference)
    base = np.array(cost[native.BLOCK, NATIVE_SLOTS])
    print(f"{n} designs in one run_many call, {kept / n:.0f} kept steps per design, {rounds} rounds")
    print(f"{'block':>5s} {'slots':>5s} {'engine':>7s} {'ms/design':>9s} {'vs now':>7s} "
          f"{'simulated/kept':>14s} {'same outcomes':>13s}")
    for v in variants:
        engine = v[2] if len(v) > 2 else "rollout"
        print(f"{v[0]:5d} {v[1]:5d} {engine:>7s} {np.median(cost[v]):9.3f} "
              f"{np.median(np.array(cost[v]) / base):7.3f} {simulated[v] / kept:14.3f} {str(agree[v]):>13s}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300, int(sys.argv[2]) if len(sys.argv) > 2 else 3)
