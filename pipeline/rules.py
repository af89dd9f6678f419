"""The outcome rules of `conf/outcome`, applied to a recorded stretch of a jump all at once.

The stepping loops (pipeline/jump.py: Python torques per step, or an engine's native wire) only
record states and contacts into a `StepLog` and switch the wire off at lift-off; everything else is
decided here, on whole arrays, after each block of steps. A block cannot change what happened
before it, so deciding per block gives exactly the outcome of checking after every step: the run
is cut at the first state where a rule fires, and states simulated past it are ignored.

Per state k (after step k), in this order, the first rule that fires ends the run:
unstable (non-finite state, absurd speed or penetration; the state is not counted), fell (trunk,
actuator, thigh or shank in contact), touch-down with the jump height not above the threshold,
landed and settled (only the foot in contact and kinetic energy below `settle_speed` for
`settle_time`), no lift-off by `liftoff_timeout`. Without early stopping only the first two end a
run before `max_time`. A wire that degenerates in stance (no defined torque) ends it as unstable.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.config import JumpConfig
from pipeline.outcome import FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNFINISHED, UNSTABLE, Outcome
from pipeline.robot import MM, Robot


class StepLog:
    """Preallocated per-state arrays of one jump, reused across designs. Row k is the state after
    k steps (row 0: the crouch); foot/body/depth of row k are the contacts found at that state;
    work[k] is the tendon work done in steps 1..k; tension[k] is the tension during step k + 1."""

    def __init__(self, max_steps: int):
        rows = max_steps + 1
        self.q = np.zeros((rows, 6))
        self.qd = np.zeros((rows, 6))
        self.foot = np.zeros(rows, dtype=bool)
        self.body = np.zeros(rows, dtype=bool)
        self.depth = np.zeros(rows)
        self.work = np.zeros(rows)
        self.tension = np.zeros(rows)
        self.start((0.0,) * 6, (0.0,) * 6)

    def start(self, q: tuple, qd: tuple) -> None:
        self.n = 0  # steps done
        self.q[0], self.qd[0], self.work[0] = q, qd, 0.0
        self.liftoff: int | None = None  # first state off the ground while the wire pulled
        self.broken = False  # the wire degenerated at state n: no step after it

    def stance(self) -> bool:
        return self.liftoff is None


@dataclass(frozen=True)
class Stop:
    """Where a run ends: state index, the reason, and the events seen up to it."""

    k: int
    reason: str
    unstable: bool
    fell: bool
    liftoff: int | None  # state index of lift-off, if it happened before the stop
    touchdown: int | None  # state index of the first touch-down after lift-off


class Rules:
    """The rules of one configuration, with every threshold converted once."""

    def __init__(self, robot: Robot, cfg: JumpConfig):
        sim, out = cfg.sim, cfg.outcome
        self.robot, self.gravity, self.dt = robot, sim.gravity, sim.dt
        self.early_stop = sim.early_stop
        self.tolerance = out.contact_distance * MM
        self.threshold = out.height_threshold * MM
        self.settle_energy = 0.5 * robot.mass * out.settle_speed**2
        self.settle_steps = max(1, round(out.settle_time / sim.dt))
        self.max_steps = round(sim.max_time / sim.dt)
        self.timeout_steps = round(out.liftoff_timeout / sim.dt)
        self.timeout = out.liftoff_timeout
        self.max_speed = out.unstable_speed
        self.max_rate = out.unstable_speed / robot.lengths[3]  # [rad/s] a foot tip faster than unstable_speed
        self.max_depth = out.unstable_penetration * MM

    def _unstable(self, log: StepLog, a: int, b: int) -> np.ndarray:
        q, qd = log.q[a:b], log.qd[a:b]
        with np.errstate(invalid="ignore"):
            return (~np.isfinite(q).all(axis=1) | ~np.isfinite(qd).all(axis=1)
                    | (log.depth[a:b] > self.max_depth) | (np.abs(qd[:, :2]).max(axis=1) > self.max_speed)
                    | (np.abs(qd[:, 2:]).max(axis=1) > self.max_rate))

    def may_stop(self, log: StepLog, since: int) -> bool:
        """Cheap test whether a rule can fire at a state in since+1..n; False means none can."""
        a, n = since + 1, log.n + 1
        lo = log.liftoff
        return bool(log.broken or n - 1 >= self.max_steps or log.body[a:n].any()
                    or (lo is not None and log.foot[max(a, lo + 1):n].any())
                    or (self.early_stop and (lo is None or lo > self.timeout_steps) and n - 1 >= self.timeout_steps)
                    or self._unstable(log, a, n).any())

    def stop(self, log: StepLog) -> Stop | None:
        """The first state in 1..n at which a rule ends the run, or None if the run goes on."""
        n, lo = log.n, log.liftoff
        # candidates (state, precedence, reason); at equal states the earlier rule wins
        found: list[tuple[int, int, str]] = []
        first = _first(self._unstable(log, 1, n + 1))
        if first is not None:
            found.append((first + 1, 0, "unstable"))
        first = _first(log.body[1:n + 1])
        if first is not None:
            found.append((first + 1, 1, "fell"))
        touchdown = None
        if lo is not None:
            first = _first(log.foot[lo + 1:n + 1])
            touchdown = None if first is None else lo + 1 + first
        if touchdown is not None and self.early_stop:
            heel, toe, _ = self.robot.heights_of(log.q[1:touchdown + 1])
            if min(heel.max(), toe.max()) <= self.threshold:
                found.append((touchdown, 2, "touchdown_below_threshold"))
            else:
                settled = self._settled(log, touchdown, n)
                if settled is not None:
                    found.append((settled, 3, "landed_settled"))
        if self.early_stop and (lo is None or lo > self.timeout_steps) and n >= self.timeout_steps:
            found.append((self.timeout_steps, 4, "no_liftoff_timeout"))
        if log.broken:
            found.append((n, 5, "degenerate_wire_in_motion"))
        if n >= self.max_steps:
            found.append((n, 6, "max_time"))
        if not found:
            return None
        k, _, reason = min(found)
        # a state that is unstable or fell is not looked at further: no lift-off or touch-down there
        cut = k if reason in ("unstable", "fell") else k + 1
        return Stop(k, reason, reason in ("unstable", "degenerate_wire_in_motion"), reason == "fell",
                    lo if lo is not None and lo < cut else None,
                    touchdown if touchdown is not None and touchdown < cut else None)

    def _settled(self, log: StepLog, touchdown: int, n: int) -> int | None:
        """First state at which the foot alone has touched with little kinetic energy for settle_steps
        states in a row, counting from the touch-down on."""
        rows = slice(touchdown, n + 1)
        kinetic, _ = self.robot.energies(log.q[rows], log.qd[rows], self.gravity)
        calm = log.foot[rows] & (kinetic < self.settle_energy)
        m = self.settle_steps
        if calm.sum() < m:
            return None
        total = np.concatenate(([0], np.cumsum(calm)))
        window = total[m:] - total[:-m]  # window[i]: calm states in i .. i + m - 1
        first = _first(window == m)
        return None if first is None else touchdown + first + m - 1

    def outcome(self, log: StepLog, stop: Stop, wire_length: Callable[[tuple], float], stroke: float,
                tension: float) -> Outcome:
        """The outcome row of a run cut at `stop`; `wire_length(theta)` gives the wire length [m]."""
        robot, k, lo = self.robot, stop.k, stop.liftoff
        last = k - 1 if stop.reason == "unstable" else k  # a blown-up state does not count
        if last >= 1:
            heel, toe, com = (h.max() for h in robot.heights_of(log.q[1:last + 1]))
        else:
            heel = toe = com = -math.inf
        lifted = lo is not None
        at = lo if lifted else k  # the energy budget at lift-off, else at the end
        kinetic, potential = robot.mechanical_energy(tuple(log.q[at]), tuple(log.qd[at]), self.gravity)
        e0 = sum(robot.mechanical_energy(tuple(log.q[0]), tuple(log.qd[0]), self.gravity))
        travel = wire_length(robot.crouch) - wire_length(tuple(log.q[at, 3:]))
        spring = 0.5 * robot.kp * sum((log.q[at, 3 + i] - robot.crouch[i]) ** 2 for i in range(3))
        gain = kinetic + potential - e0
        wire_work = tension * min(travel, stroke)
        height = min(heel, toe)
        t_lo = lo * self.dt if lifted else math.nan
        touched = stop.touchdown is not None
        if stop.unstable:
            category = UNSTABLE
        elif not lifted or t_lo > self.timeout:
            category = NO_LIFTOFF
        elif height <= self.threshold:
            category = TOO_LOW
        elif stop.fell:
            category = FELL
        elif not touched:
            category = UNFINISHED
        else:
            category = SUCCESS
        return Outcome(
            category=category,
            stop_reason=stop.reason,
            lifted_off=lifted,
            t_liftoff=t_lo,
            max_heel=float(heel) / MM,
            max_toe=float(toe) / MM,
            height=float(height) / MM,
            max_com=float(com) / MM,
            touched_down=touched,
            t_touchdown=stop.touchdown * self.dt if touched else math.nan,
            fell=stop.fell,
            landed_upright=touched and not stop.fell and stop.reason != "touchdown_below_threshold",
            t_end=k * self.dt,
            steps=k,
            wire_travel=travel / MM,
            wire_work=wire_work,
            tendon_work=float(log.work[at]),
            energy_gain=gain,
            spring_energy=spring,
            energy_excess=gain + spring - wire_work,
        )


def _first(flags: np.ndarray) -> int | None:
    """Index of the first True, or None."""
    i = int(np.argmax(flags)) if len(flags) else 0
    return i if len(flags) and flags[i] else None
