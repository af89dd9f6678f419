"""MuJoCo's own batching for the native wire: `mujoco.rollout` with a model copy per design (the engine
today) vs `mujoco.batch.Batch` (one model, per-simulation fields via `expand`), on one or two threads,
vs two processes; and what per-simulation parameters cost.

Work: the kept steps of the same designs (benchmarks/mujoco_traces.py) with their tensions, SLOTS
designs side by side in blocks of BLOCK steps, a design leaving after the block that ends its run
(as the pipeline's loop, without its Python rules). Every variant steps the same (design, step)
pairs; the table gives CPU time (process time: all threads) and wall time per simulated step,
medians over rounds with variants alternating, and the largest |q| difference from the pipeline's
states. "Batch, varied" gives every simulation its own friction, timestep, masses (set_const) and
pulley sites; the physics then differs, so only its cost is compared.

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_batching.py [n_designs] [rounds]
"""

from __future__ import annotations

import copy
import multiprocessing
import sys
import time

import mujoco
import numpy as np
from mujoco import batch, rollout

from benchmarks.mujoco_traces import collect, mujoco_jumper

SLOTS, BLOCK = 32, 48
CTRL = int(mujoco.mjtState.mjSTATE_CTRL)


class Work:
    """The traces as per-design site positions, controls padded to whole blocks, and states."""

    def __init__(self, n: int):
        self.traces = collect(n)
        self.jumper = mujoco_jumper()
        eng, m = self.jumper.engine, self.jumper.engine.model
        self.model, self.q0 = m, np.array(self.jumper.robot.crouch_pose())
        self.sites = []
        for tr in self.traces:
            eng._move_sites(m, {1: tr.p1a, 2: tr.p2a})
            self.sites.append(m.site_pos.copy())
        self.blocks = [-(-len(tr.tension) // BLOCK) for tr in self.traces]
        self.ctrl = np.zeros((len(self.traces), max(self.blocks) * BLOCK, m.nu))
        self.ctrl[:, :, 1:] = self.jumper.robot.crouch
        for i, tr in enumerate(self.traces):
            self.ctrl[i, :len(tr.tension), 0] = -tr.tension
        self.simulated = sum(self.blocks) * BLOCK
        self.slot_models = [copy.copy(m) for _ in range(SLOTS)]  # as the engine: made once (~0.2 ms each)

    def groups(self, part=slice(None)):
        idx = np.arange(len(self.traces))[part]
        return [idx[i:i + SLOTS] for i in range(0, len(idx), SLOTS)]

    def error(self, i: int, qpos: np.ndarray) -> float:
        k = len(self.traces[i].tension)
        return float(np.abs(qpos[:k] - self.traces[i].q).max())


def run_rollout(work: Work, nthread: int, part=slice(None)) -> float:
    """The engine's pattern: mujoco.rollout with one model copy per design."""
    m, size, err = work.model, 1 + work.model.nq + work.model.nv, 0.0
    pool = rollout.Rollout(nthread=nthread)
    datas = [mujoco.MjData(m) for _ in range(max(nthread, 1))]
    for group in work.groups(part):
        models = work.slot_models[:len(group)]
        for model, i in zip(models, group, strict=True):
            model.site_pos[:] = work.sites[i]
        state = np.zeros((len(group), size))
        state[:, 1:1 + m.nq] = work.q0
        qpos = np.empty((len(group), work.ctrl.shape[1], m.nq))
        active = np.arange(len(group))
        for b in range(max(work.blocks[i] for i in group)):
            active = active[[work.blocks[group[a]] > b for a in active]]
            out = np.empty((len(active), BLOCK, size))
            sensors = np.empty((len(active), BLOCK, m.nsensordata))
            pool.rollout([models[a] for a in active], datas, state[active],
                         work.ctrl[group[active], b * BLOCK:(b + 1) * BLOCK], control_spec=CTRL, skip_checks=True,
                         nstep=BLOCK, initial_warmstart=None, state=out, sensordata=sensors)
            state[active] = out[:, -1]
            qpos[active, b * BLOCK:(b + 1) * BLOCK] = out[:, :, 1:1 + m.nq]
        err = max(err, *(work.error(i, qpos[a]) for a, i in enumerate(group)))
    pool.close()
    return err


def run_batch(work: Work, nthread: int, record=("qpos", "qvel", "sensordata"), vary=False, sensors=True,
              part=slice(None)) -> float:
    """One Batch of SLOTS simulations per group: site_pos (and with `vary` more fields) per simulation."""
    m = work.model
    if not sensors:
        m = copy.copy(m)
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
    b = batch.Batch(m, SLOTS, nthread=nthread)
    site_pos = b.expand("site_pos")
    if vary:
        rng = np.random.default_rng(1)
        b.expand("geom_friction")[:, :, 0] = rng.uniform(0.6, 1.0, (SLOTS, 1))
        b.expand("pair_friction")[:, :, :2] = rng.uniform(0.6, 1.0, (SLOTS, 1, 1))
        b.expand("opt.timestep")[:] = rng.uniform(0.9e-3, 1.1e-3, SLOTS)
        b.expand("body_mass")[:, 1:] = m.body_mass[1:] * rng.uniform(0.95, 1.05, (SLOTS, 1))
        b.set_const()
    qpos_b, qvel_b = b.bind("qpos"), b.bind("qvel")
    err = 0.0
    for group in work.groups(part):
        n = len(group)
        site_pos[:n] = np.array([work.sites[i] for i in group])
        b.reset(np.arange(n), stage=0)
        qpos_b[:n], qvel_b[:n] = work.q0, 0.0
        qpos = np.empty((n, work.ctrl.shape[1], m.nq))
        active = np.arange(n)
        for k in range(max(work.blocks[i] for i in group)):
            active = active[[work.blocks[group[a]] > k for a in active]]
            rec = b.rollout(BLOCK, work.ctrl[group[active], k * BLOCK:(k + 1) * BLOCK], control_spec=CTRL,
                            record=record, ids=active)
            qpos[active, k * BLOCK:(k + 1) * BLOCK] = rec["qpos"]
        if not vary:
            err = max(err, *(work.error(i, qpos[a]) for a, i in enumerate(group)))
    return err


WORK: Work | None = None  # set before the worker processes fork, so they share it


def _half(part):
    t = time.process_time()
    run_batch(WORK, 1, part=part)
    return time.process_time() - t


def run_processes(pool) -> float:
    """Two worker processes, each a Batch on one thread over half the designs; CPU of both."""
    return sum(pool.map(_half, [slice(0, None, 2), slice(1, None, 2)]))


def main(n: int, rounds: int) -> None:
    global WORK
    work = WORK = Work(n)
    variants = {
        "rollout, model per design, 1 thread": lambda: run_rollout(work, 0),
        "rollout, model per design, 2 threads": lambda: run_rollout(work, 2),
        "Batch, 1 thread": lambda: run_batch(work, 1),
        "Batch, 2 threads": lambda: run_batch(work, 2),
        "Batch, 1 thread, no sensors, record ten_length+qfrc_actuator": lambda: run_batch(
            work, 1, record=("qpos", "qvel", "ten_length", "qfrc_actuator"), sensors=False),
        "Batch, 1 thread, varied friction/dt/masses/sites": lambda: run_batch(work, 1, vary=True),
    }
    cpu = {k: [] for k in [*variants, "2 processes x Batch, 1 thread"]}
    wall = {k: [] for k in cpu}
    err = {}
    with multiprocessing.get_context("fork").Pool(2) as pool:
        pool.map(_half, [slice(0, 8), slice(8, 16)])  # warm the workers
        for _ in range(rounds):
            for name, fn in variants.items():
                c, w = time.process_time(), time.perf_counter()
                err[name] = fn()
                cpu[name].append((time.process_time() - c) / work.simulated * 1e6)
                wall[name].append((time.perf_counter() - w) / work.simulated * 1e6)
            name = "2 processes x Batch, 1 thread"
            w = time.perf_counter()
            cpu[name].append(run_processes(pool) / work.simulated * 1e6)
            wall[name].append((time.perf_counter() - w) / work.simulated * 1e6)
            err[name] = float("nan")
    base = np.array(wall["rollout, model per design, 1 thread"])
    print(f"{len(work.traces)} designs, {work.simulated} simulated steps, {SLOTS} side by side, blocks of {BLOCK}, "
          f"{rounds} rounds")
    print(f"{'variant':62s} {'CPU us/step':>11s} {'wall us/step':>12s} {'wall vs first':>13s} {'max |dq|':>8s}")
    for name in cpu:
        print(f"{name:62s} {np.median(cpu[name]):11.2f} {np.median(wall[name]):12.2f} "
              f"{np.median(np.array(wall[name]) / base):13.3f} {err[name]:8.1e}")
    print("(2 processes: CPU is the two workers' own; wall is the parent's, around pool.map)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300, int(sys.argv[2]) if len(sys.argv) > 2 else 3)
