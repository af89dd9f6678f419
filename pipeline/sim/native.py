"""Stepping in an engine that runs the wire itself (`NativeWireEngine`: MuJoCo), many designs side by side.

Each run occupies a slot; all slots advance one block of steps per engine call, and a slot whose run has
ended takes the next run. A step's tension is decided at the state it starts from, so a block runs on a
plan (for a run in stance, the tension its next step is known to get); a run whose states contradict its
plan keeps the states up to the first wrong step and goes on from there, that step's tension now known:
the result of deciding the tension before every step, and no block runs twice. A slot's state is all its
future depends on, so results depend on neither neighbours, block length nor batch size.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from pipeline.model.robot import Placement, Robot
from pipeline.sim.engine import NativeWireEngine
from pipeline.sim.rules import Derived, Rules, StepLogs
from pipeline.sim.stepping import Finish, Run
from pipeline.sim.stroke import stroke_share

BLOCK = 48  # steps per engine call; a run's steps past its stop are waste, ~BLOCK / 2 on average


class _Wires:
    """What the plan of each slot's run reads, as arrays over the engine's slots."""

    def __init__(self, capacity: int):
        self.tension = np.zeros(capacity)  # [N] the run's tension
        self.stroke = np.zeros(capacity)  # [m]
        self.length0 = np.zeros(capacity)  # [m] the wire's length at the crouch
        self.next = np.zeros(capacity)  # [N] the tension of the run's next step, as far as known
        self.dt = 0.0  # [s] the runs' timestep (the runs of one engine share it)

    def load(self, slot: int, run: Run) -> None:
        spec = run.spec
        self.tension[slot], self.stroke[slot] = spec.tension, spec.stroke
        self.length0[slot] = run.wire.length(spec.robot.crouch)
        self.next[slot] = spec.tension
        self.dt = spec.dt


def step_native(engine: NativeWireEngine, runs: Sequence[Run], finish: Finish) -> None:
    """The stepping contract (pipeline.sim.stepping) for an engine that runs the wire natively."""
    if not runs:
        return
    # The runs share the robot's geometry, timestep and limits (so `robot` places every slot and `rules`
    # counts every slot's steps); each slot's own robot (masses, crouch) and rules judge its run.
    robot, rules = runs[0].spec.robot, runs[0].rules
    bank = StepLogs(engine.capacity, rules.max_steps)
    logs = bank.logs
    wires = _Wires(engine.capacity)
    pending = deque(enumerate(runs))
    free = list(range(engine.capacity))[::-1]
    active: dict[int, int] = {}  # slot -> run index
    judge: list[Rules] = [rules] * engine.capacity  # slot -> its run's rules
    while pending or active:
        while free and pending:
            slot = free.pop()
            i, run = pending.popleft()
            engine.load(slot, run.spec)
            engine.start(run.spec.robot.crouch_pose(), slot)
            logs[slot].start(*engine.state(slot))
            wires.load(slot, run)
            active[slot] = i
            judge[slot] = run.rules
        slots = sorted(active)
        steps = min(BLOCK, rules.max_steps - max(logs[s].n for s in slots))
        may_stop = _advance(engine, bank, wires, robot, rules, [judge[s] for s in slots], slots, steps)
        for r in np.flatnonzero(may_stop):
            slot = slots[r]
            stop = judge[slot].stop(logs[slot])
            if stop is not None:
                finish(active.pop(slot), logs[slot], stop)
                free.append(slot)


def _derive(judges: list[Rules], q: np.ndarray, qd: np.ndarray, depth: np.ndarray, place: Placement) -> Derived:
    """`Rules.derive` of each slot's block (k x steps) by its own rules: one call per distinct rules."""
    if all(r is judges[0] for r in judges):
        return judges[0].derive(q, qd, depth, place)
    k, steps = q.shape[:2]
    rows = np.arange(k * steps).reshape(k, steps)
    parts: Derived | None = None
    for rules in dict.fromkeys(judges):
        mine = np.array([r is rules for r in judges])
        at = rows[mine].ravel()
        sub = Placement(place.rot[at], place.shift[at])
        part = rules.derive(q[mine], qd[mine], depth[mine], sub)
        if parts is None:
            parts = Derived(*(np.empty((k, steps), dtype=v.dtype) for v in part))
        for whole, values in zip(parts, part, strict=True):
            whole[mine] = values
    return parts  # type: ignore[return-value]


def _advance(engine: NativeWireEngine, bank: StepLogs, wires: _Wires, robot: Robot, rules: Rules,
             judges: list[Rules], slots: list[int], steps: int) -> np.ndarray:
    """One block for the slots (`judges`: each slot's rules); per slot, whether a rule may have fired
    in it (`Rules.may_stop_rows`)."""
    logs = [bank.logs[s] for s in slots]
    k, ids = len(slots), np.array(slots)
    n = np.array([log.n for log in logs])
    stance = np.array([log.stance() for log in logs])
    plan = np.zeros((k, steps))
    plan[stance] = wires.next[ids[stance], None]
    start = engine.checkpoint(slots)
    q, qd, length, torque, after, rate = engine.rollout(slots, plan, torques=stance, flight=~stance)
    place = robot.place(q.reshape(-1, 6))
    # body: the links whose contact is a fall (Robot.fall); any: every box, for the penetration depth
    foot_low, body_low, any_low = (low.reshape(k, steps) for low in robot.ground_clearances(place))
    foot = foot_low <= rules.tolerance
    kept = np.full(k, steps)  # states of the block that stay
    rows = np.flatnonzero(stance)  # from lift-off on the wire stays off: no other plan can be wrong
    if len(rows):
        # step s's tension is decided at the state it starts from: foot down in states 1..s, and the share of
        # the step within the stroke (`stroke_share`)
        at = ids[rows]
        on_ground = np.concatenate((np.ones((len(rows), 1), bool), np.logical_and.accumulate(foot[rows, :-1], 1)), 1)
        share = stroke_share(wires.length0[at, None] - length[rows], -rate[rows], wires.stroke[at, None], wires.dt)
        wanted = np.where(on_ground, wires.tension[at, None] * share, 0.0)
        differ = wanted != plan[rows]
        if (robot.kp_flight, robot.kd_flight) != (robot.kp, robot.kd):  # from lift-off on, the landing PD
            differ |= ~on_ground
        wrong = np.flatnonzero(differ.any(axis=1))
        if len(wrong):  # keep states 1..s (the plan up to step s was right), go on from state s
            s = np.argmax(differ[wrong], axis=1)
            back = rows[wrong]
            kept[back] = s
            wires.next[ids[back]] = wanted[wrong, s]
            engine.restore(ids[back].tolist(), np.where((s > 0)[:, None], after[back, s - 1], start[back]))
    valid = np.arange(steps) < kept[:, None]
    off = valid & ~foot
    lifted = stance & off.any(axis=1)
    liftoff = np.where(lifted, n + 1 + np.argmax(off, axis=1), [-1 if log.liftoff is None else log.liftoff
                                                                for log in logs])
    body = body_low <= rules.tolerance
    depth = np.maximum(0.0, -any_low)
    derived = _derive(judges, q, qd, depth, place)
    bank.write(slots, n, kept, q, qd, foot, body, depth, _work(bank, slots, n, q, torque, stance), plan, derived)
    for log, lo in zip(logs, liftoff.tolist(), strict=True):
        log.liftoff = None if lo < 0 else lo
    return rules.may_stop_rows(foot & valid, body & valid, derived.unstable & valid, n + 1, liftoff, n + kept)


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
