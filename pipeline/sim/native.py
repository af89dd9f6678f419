"""Many designs side by side in an engine that runs the wire itself (`NativeWire`: MuJoCo).

Each design occupies a slot; all occupied slots advance one block of steps per engine call, and a
slot whose run has ended takes the next design. Per block the tension of every step is planned
(on while the foot has stayed on the ground and the wire is within its stroke, else off) and the
designs whose states contradict their plan re-run the block from its start with the plan corrected,
until every plan agrees: the result is that of deciding the tension before every step. The rules
of pipeline/rules.py then look at each design's log exactly as for the Python loop. Because a
slot's state is all its future depends on, a design's result does not depend on its neighbours,
on the block length or on the batch size (tests/test_native.py checks this).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from pipeline.model.robot import MM, Placement
from pipeline.sim.rules import Derived, StepLog, Stop

if TYPE_CHECKING:
    from pipeline.model.tendon import Wire
    from pipeline.sim.engine import NativeWire
    from pipeline.sim.jumper import Jumper

BLOCK = 48  # steps per engine call; a run's steps past its stop are waste, ~BLOCK / 2 on average


class NativeBatch:
    """The slots of one `NativeWire` engine and one `StepLog` per slot."""

    def __init__(self, jumper: Jumper):
        self.jumper = jumper
        self.engine: NativeWire = jumper.engine  # type: ignore[assignment]
        self.logs = [StepLog(jumper.rules.max_steps) for _ in range(self.engine.capacity)]

    def simulate(self, wires: list[Wire], finish: Callable[[int, Wire, StepLog, Stop], None]) -> None:
        """Run every design; `finish(i, wire, log, stop)` is called as soon as design i has stopped (the
        log is reused afterwards)."""
        jumper, eng, rules = self.jumper, self.engine, self.jumper.rules
        crouch_q, crouch = jumper.robot.crouch_pose(), jumper.robot.crouch
        pending = deque(enumerate(wires))
        free = list(range(eng.capacity))[::-1]
        active: dict[int, tuple[int, Wire, float]] = {}  # slot -> (design index, wire, length at crouch)
        while pending or active:
            while free and pending:
                slot = free.pop()
                i, wire = pending.popleft()
                eng.set_pulleys(wire.p1a, wire.p2a, slot)
                eng.start(crouch_q, slot)
                self.logs[slot].start(*eng.state(slot))
                active[slot] = (i, wire, wire.length(crouch))
            slots = sorted(active)
            steps = min(BLOCK, min(rules.max_steps - self.logs[s].n for s in slots))
            for r in np.flatnonzero(self._advance(slots, [active[s][2] for s in slots], steps)):
                slot = slots[r]
                stop = rules.stop(self.logs[slot])
                if stop is not None:
                    i, wire, _ = active.pop(slot)
                    finish(i, wire, self.logs[slot], stop)
                    free.append(slot)

    def _advance(self, slots: list[int], lengths0: list[float], steps: int) -> np.ndarray:
        """One block for the slots; per slot, whether a rule may have fired in it (`Rules.may_stop`)."""
        jumper, eng = self.jumper, self.engine
        cfg, robot, tol = jumper.cfg, jumper.robot, jumper.rules.tolerance
        tension = cfg.actuator.tension
        stroke = cfg.actuator.stroke * MM if cfg.actuator.stroke_limit else np.inf
        logs = [self.logs[s] for s in slots]
        stance = np.array([log.stance() for log in logs])
        length0 = np.array(lengths0)[:, None]
        k = len(slots)
        plan = np.where(stance, tension, 0.0)[:, None].repeat(steps, axis=1)
        start = eng.checkpoint(slots)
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
            block = eng.rollout([slots[r] for r in rows], plan[rows])
            q[rows], qd[rows], length[rows], torque[rows] = block
            place = robot.place(block.q.reshape(-1, 6))
            rot[rows], shift[rows] = (v.reshape(len(rows), steps, 4) for v in place)
            lows = robot.clearances(place)
            foot_low[rows], body_low[rows] = (low.reshape(len(rows), steps) for low in lows)
            # step s's tension is decided at the state it starts from: foot down in states 1..s, within stroke
            foot = foot_low[rows] <= tol
            on_ground = np.concatenate((np.ones((len(rows), 1), bool), np.logical_and.accumulate(foot[:, :-1], 1)), 1)
            wanted = np.where(stance[rows, None] & on_ground & (length0[rows] - length[rows] < stroke), tension, 0.0)
            differ = wanted != plan[rows]
            wrong = np.flatnonzero(differ.any(axis=1))
            for j in wrong:
                s = int(np.argmax(differ[j]))
                plan[rows[j], s:] = wanted[j, s]
            rows = rows[wrong]
            eng.restore([slots[r] for r in rows], start[rows])
        theta0 = np.array([log.q[log.n, 3:] for log in logs])
        turn = np.diff(np.concatenate((theta0[:, None], q[:, :, 3:]), axis=1), axis=1)
        # a running sum from each slot's work so far, so the rounding does not depend on block boundaries
        done = np.array([log.work[log.n] for log in logs])
        work = np.cumsum(np.concatenate((done[:, None], (torque * turn).sum(axis=2)), axis=1), axis=1)[:, 1:]
        foot, body = foot_low <= tol, body_low <= tol
        depth = np.maximum(0.0, -np.minimum(foot_low, body_low))
        derived = jumper.rules.derive(q, qd, depth, Placement(rot.reshape(-1, 4), shift.reshape(-1, 4)))
        first = np.array([log.n + 1 for log in logs])
        liftoff = np.where(stance & ~foot.all(axis=1), first + np.argmin(foot, axis=1),
                           [-1 if log.liftoff is None else log.liftoff for log in logs])
        for r, log in enumerate(logs):
            log.write(q[r], qd[r], foot[r], body[r], depth[r], work[r], plan[r],
                      Derived(*(column[r] for column in derived)))
            log.liftoff = None if liftoff[r] < 0 else int(liftoff[r])
        return jumper.rules.may_stop_rows(foot, body, derived.unstable, first, liftoff, first + steps - 1)
