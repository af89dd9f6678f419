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
from pipeline.sim.rules import StepLogs
from pipeline.sim.stepping import Finish, Run

BLOCK = 48  # steps per engine call; a run's steps past its stop are waste, ~BLOCK / 2 on average


def step_native(engine: NativeWireEngine, runs: Sequence[Run], finish: Finish) -> None:
    """The stepping contract (pipeline.sim.stepping) for an engine that runs the wire natively."""
    if not runs:
        return
    bank = StepLogs(engine.capacity, runs[0].rules.max_steps)  # every run of the call has the same rules
    logs = bank.logs
    pending = deque(enumerate(runs))
    free = list(range(engine.capacity))[::-1]
    active: dict[int, tuple[int, Run, float]] = {}  # slot -> (run index, run, wire length at the crouch)
    while pending or active:
        while free and pending:
            slot = free.pop()
            i, run = pending.popleft()
            robot = run.spec.robot
            log = logs[slot]
            engine.load(slot, run.spec)
            engine.start(robot.crouch_pose(), slot)
            log.start(*engine.state(slot))
            active[slot] = (i, run, run.wire.length(robot.crouch))
        slots = sorted(active)
        steps = min(BLOCK, min(active[s][1].rules.max_steps - logs[s].n for s in slots))
        may_stop = _advance(engine, bank, slots, [active[s][1] for s in slots], [active[s][2] for s in slots],
                            steps)
        for r in np.flatnonzero(may_stop):
            slot = slots[r]
            i, run, _ = active[slot]
            stop = run.rules.stop(logs[slot])
            if stop is not None:
                del active[slot]
                finish(i, logs[slot], stop)
                free.append(slot)


def _advance(engine: NativeWireEngine, bank: StepLogs, slots: list[int], runs: list[Run], lengths0: list[float],
             steps: int) -> np.ndarray:
    """One block for the slots; per slot, whether a rule may have fired in it (`Rules.may_stop_rows`)."""
    robot, rules = runs[0].spec.robot, runs[0].rules  # shared by every run of the call
    logs = [bank.logs[s] for s in slots]
    tol = rules.tolerance
    stance = np.array([log.stance() for log in logs])
    tension = np.array([run.spec.tension for run in runs])
    plan = np.zeros((len(slots), steps))
    plan[stance] = tension[stance, None]
    start = engine.checkpoint(slots)
    block = engine.rollout(slots, plan, torques=stance)
    q, qd, length, torque, after = block  # the first run's arrays; re-runs overwrite their rows from s on
    rot, shift = (v.reshape(len(slots), steps, 4) for v in robot.place(q.reshape(-1, 6)))
    foot_low, body_low = (low.reshape(len(slots), steps) for low in robot.clearances(Placement(
        rot.reshape(-1, 4), shift.reshape(-1, 4))))
    # only runs in stance can have a wrong plan: from lift-off on the wire stays off
    rows = np.flatnonzero(stance)
    stroke = np.array([runs[r].spec.stroke for r in rows])[:, None]
    length0 = np.array([lengths0[r] for r in rows])[:, None]
    tension = tension[rows, None]
    while len(rows):
        # step s's tension is decided at the state it starts from: foot down in states 1..s, within stroke
        foot = foot_low[rows] <= tol
        on_ground = np.concatenate((np.ones((len(rows), 1), bool), np.logical_and.accumulate(foot[:, :-1], 1)), 1)
        wanted = np.where(on_ground & (length0 - length[rows] < stroke), tension, 0.0)
        differ = wanted != plan[rows]
        wrong = np.flatnonzero(differ.any(axis=1))
        reruns: dict[int, list[int]] = {}
        for j in wrong:
            s = int(np.argmax(differ[j]))
            plan[rows[j], s:] = wanted[j, s]
            reruns.setdefault(s, []).append(rows[j])
        # states 1..s are those of the plan up to s, which stays: re-run from the first wrong step s
        for s, group in sorted(reruns.items()):
            engine.restore([slots[r] for r in group], after[group, s - 1] if s else start[group])
            block = engine.rollout([slots[r] for r in group], plan[group, s:])
            q[group, s:], qd[group, s:] = block.q, block.qd
            length[group, s:], torque[group, s:] = block.wire_length, block.wire_torque
            after[group, s:] = block.checkpoints
            place = robot.place(block.q.reshape(-1, 6))
            rot[group, s:], shift[group, s:] = (v.reshape(len(group), steps - s, 4) for v in place)
            lows = robot.clearances(place)
            foot_low[group, s:], body_low[group, s:] = (low.reshape(len(group), steps - s) for low in lows)
        rows, stroke, length0, tension = rows[wrong], stroke[wrong], length0[wrong], tension[wrong]
    n = np.array([log.n for log in logs])
    work = _work(bank, slots, n, q, torque, stance)
    foot, body = foot_low <= tol, body_low <= tol
    depth = np.maximum(0.0, -np.minimum(foot_low, body_low))
    derived = rules.derive(q, qd, depth, Placement(rot.reshape(-1, 4), shift.reshape(-1, 4)))
    first = n + 1
    liftoff = np.where(stance & ~foot.all(axis=1), first + np.argmin(foot, axis=1),
                       [-1 if log.liftoff is None else log.liftoff for log in logs])
    bank.write(slots, n, q, qd, foot, body, depth, work, plan, derived)
    for log, lo in zip(logs, liftoff.tolist(), strict=True):
        log.liftoff = None if lo < 0 else lo
    return rules.may_stop_rows(foot, body, derived.unstable, first, liftoff, first + steps - 1)


def _work(bank: StepLogs, slots: list[int], n: np.ndarray, q: np.ndarray, torque: np.ndarray,
          stance: np.ndarray) -> np.ndarray:
    """The wire's work after each state of the block (k x steps): a running sum from each slot's work
    so far, so the rounding does not depend on block boundaries. Only the work up to lift-off is ever
    read (`Rules.outcome`), so the slots in flight keep theirs (their torques are not computed)."""
    done = bank.work[slots, n]
    work = np.repeat(done[:, None], q.shape[1], axis=1)
    rows = np.flatnonzero(stance)
    if len(rows):
        at = np.asarray(slots)[rows]
        turn = np.diff(np.concatenate((bank.q[at, n[rows], None, 3:], q[rows, :, 3:]), axis=1), axis=1)
        steps = (torque[rows] * turn).sum(axis=2)
        work[rows] = np.cumsum(np.concatenate((done[rows, None], steps), axis=1), axis=1)[:, 1:]
    return work
