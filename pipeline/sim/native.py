"""Stepping in an engine that runs the wire itself (`NativeWireEngine`: MuJoCo), many designs side by side.

Each run occupies a slot; all occupied slots advance one block of steps per engine call, and a slot
whose run has ended takes the next run. Per block the tension of every step is planned (the run's
tension while the foot has stayed on the ground and the wire is within its stroke, else off) and
the runs whose states contradict their plan re-run the block from the first step whose tension was
wrong (restored to the state that step starts from, which the plan before it produced) with the plan
corrected, until every plan agrees: the result is that of deciding the tension before every step. The rules of
pipeline/sim/rules.py then look at each run's log exactly as for the Python loop. Because a slot's
state is all its future depends on, a run's result does not depend on its neighbours, on the block
length or on the batch size (tests/test_native.py checks this). All runs of one call share the
engine (`Physics.engine_key`) and one `Rules`; their pulleys, friction, tension and stroke may differ.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from pipeline.model.robot import Placement
from pipeline.sim.engine import NativeWireEngine
from pipeline.sim.rules import Derived, StepLog
from pipeline.sim.stepping import Finish, Run

BLOCK = 48  # steps per engine call; a run's steps past its stop are waste, ~BLOCK / 2 on average


def step_native(engine: NativeWireEngine, runs: Sequence[Run], finish: Finish) -> None:
    """The stepping contract (pipeline.sim.stepping) for an engine that runs the wire natively."""
    logs: list[StepLog | None] = [None] * engine.capacity
    pending = deque(enumerate(runs))
    free = list(range(engine.capacity))[::-1]
    active: dict[int, tuple[int, Run, float]] = {}  # slot -> (run index, run, wire length at the crouch)
    while pending or active:
        while free and pending:
            slot = free.pop()
            i, run = pending.popleft()
            robot = run.spec.robot
            log = logs[slot]
            if log is None or log.capacity != run.rules.max_steps:
                log = logs[slot] = StepLog(run.rules.max_steps)
            engine.load(slot, run.spec)
            engine.start(robot.crouch_pose(), slot)
            log.start(*engine.state(slot))
            active[slot] = (i, run, run.wire.length(robot.crouch))
        slots = sorted(active)
        steps = min(BLOCK, min(active[s][1].rules.max_steps - logs[s].n for s in slots))
        may_stop = _advance(engine, slots, [active[s][1] for s in slots], [logs[s] for s in slots],
                            [active[s][2] for s in slots], steps)
        for r in np.flatnonzero(may_stop):
            slot = slots[r]
            i, run, _ = active[slot]
            stop = run.rules.stop(logs[slot])
            if stop is not None:
                del active[slot]
                finish(i, logs[slot], stop)
                free.append(slot)


def _advance(engine: NativeWireEngine, slots: list[int], runs: list[Run], logs: list[StepLog],
             lengths0: list[float], steps: int) -> np.ndarray:
    """One block for the slots; per slot, whether a rule may have fired in it (`Rules.may_stop_rows`)."""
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
    after = np.empty((k, steps, *start.shape[1:]))  # the engine's checkpoints of the block's states 1..steps
    foot_low = np.empty((k, steps))
    body_low = np.empty((k, steps))  # the links whose contact is a fall (Robot.fall)
    any_low = np.empty((k, steps))  # every box, for the penetration depth
    rot = np.empty((k, steps, 4), dtype=complex)
    shift = np.empty((k, steps, 4), dtype=complex)
    rows = np.arange(k)
    runs_from = {0: rows}  # first step to (re-)run -> the rows that run from it
    rerun = False
    while len(rows):
        for s, group in runs_from.items():
            ids = [slots[r] for r in group]
            if rerun:  # back to the state step s starts from
                engine.restore(ids, after[group, s - 1] if s else start[group])
            block = engine.rollout(ids, plan[group, s:])
            q[group, s:], qd[group, s:] = block.q, block.qd
            length[group, s:], torque[group, s:] = block.wire_length, block.wire_torque
            after[group, s:] = block.checkpoints
        place = robot.place(q[rows].reshape(-1, 6))
        rot[rows], shift[rows] = (v.reshape(len(rows), steps, 4) for v in place)
        lows = robot.ground_clearances(place)
        foot_low[rows], body_low[rows], any_low[rows] = (low.reshape(len(rows), steps) for low in lows)
        # step s's tension is decided at the state it starts from: foot down in states 1..s, within stroke
        foot = foot_low[rows] <= tol
        on_ground = np.concatenate((np.ones((len(rows), 1), bool), np.logical_and.accumulate(foot[:, :-1], 1)), 1)
        wanted = np.where(stance[rows, None] & on_ground & (length0[rows] - length[rows] < stroke[rows]),
                          tension[rows], 0.0)
        differ = wanted != plan[rows]
        wrong = np.flatnonzero(differ.any(axis=1))
        reruns: dict[int, list[int]] = {}
        for j in wrong:
            s = int(np.argmax(differ[j]))
            plan[rows[j], s:] = wanted[j, s]
            reruns.setdefault(s, []).append(rows[j])
        # states 1..s are those of the plan up to s, which stays: re-run from the first wrong step s
        runs_from = {s: np.array(group) for s, group in sorted(reruns.items())}
        rows = rows[wrong]
        rerun = True
    theta0 = np.array([log.q[log.n, 3:] for log in logs])
    turn = np.diff(np.concatenate((theta0[:, None], q[:, :, 3:]), axis=1), axis=1)
    # a running sum from each slot's work so far, so the rounding does not depend on block boundaries
    done = np.array([log.work[log.n] for log in logs])
    work = np.cumsum(np.concatenate((done[:, None], (torque * turn).sum(axis=2)), axis=1), axis=1)[:, 1:]
    foot, body = foot_low <= tol, body_low <= tol
    depth = np.maximum(0.0, -any_low)
    derived = rules.derive(q, qd, depth, Placement(rot.reshape(-1, 4), shift.reshape(-1, 4)))
    first = np.array([log.n + 1 for log in logs])
    liftoff = np.where(stance & ~foot.all(axis=1), first + np.argmin(foot, axis=1),
                       [-1 if log.liftoff is None else log.liftoff for log in logs])
    for r, log in enumerate(logs):
        log.write(q[r], qd[r], foot[r], body[r], depth[r], work[r], plan[r],
                  Derived(*(column[r] for column in derived)))
        log.liftoff = None if liftoff[r] < 0 else int(liftoff[r])
    return rules.may_stop_rows(foot, body, derived.unstable, first, liftoff, first + steps - 1)
