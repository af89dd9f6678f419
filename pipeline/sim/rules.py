"""The outcome rules of `conf/outcome`, applied to a recorded stretch of a jump all at once.

The loops only record states and contacts into a `StepLog`; the rules look at whole blocks, which gives
exactly the outcome of checking after every step (the run is cut at the first state where a rule fires).
Per state, the first rule that fires ends the run: unstable (non-finite, absurd speed or penetration), fell
(a link of `outcome.fall_links` in contact), touch-down with the height not above the threshold, landed and
settled, no lift-off by `liftoff_timeout`; without early stopping only the first two end a run early.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pipeline.model.robot import MM, Placement, Robot
from pipeline.sim.outcome import FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNFINISHED, UNSTABLE, Outcome
from pipeline.sim.spec import RunSpec


class Derived(NamedTuple):
    """What the rules read of each state, computed for whole blocks at once (`Rules.derive`)."""

    heel: np.ndarray  # [m] heights above the ground
    toe: np.ndarray
    com: np.ndarray
    kinetic: np.ndarray  # [J]
    potential: np.ndarray  # [J]
    unstable: np.ndarray  # blown up: non-finite, absurd speed or penetration


class StepLog:
    """Preallocated per-state arrays of one jump, reused across designs. Row k is the state after
    k steps (row 0: the crouch); foot/body/depth of row k are the contacts found at that state;
    work[k] is the tendon work done in steps 1..k (read only up to lift-off: the native loop stops
    adding after the block that holds it); tension[k] is the tension during step k + 1;
    the `Derived` fields are those of state k (rows 1..n). The arrays are row `row` of a `StepLogs`
    (by default one of its own)."""

    def __init__(self, max_steps: int, bank: StepLogs | None = None, row: int = 0):
        bank = StepLogs(1, max_steps, logs=False) if bank is None else bank
        self.capacity = max_steps
        self.q, self.qd, self.foot, self.body = bank.q[row], bank.qd[row], bank.foot[row], bank.body[row]
        self.depth, self.work, self.tension = bank.depth[row], bank.work[row], bank.tension[row]
        self.derived = Derived(*(column[row] for column in bank.derived))
        self.start((0.0,) * 6, (0.0,) * 6)

    def write(self, q: np.ndarray, qd: np.ndarray, foot: np.ndarray, body: np.ndarray, depth: np.ndarray,
              work: np.ndarray, tension: np.ndarray, derived: Derived) -> None:
        """Append the states n+1..n+m of m steps (and the tensions of those steps)."""
        a, b = self.n + 1, self.n + 1 + len(q)
        self.q[a:b], self.qd[a:b], self.foot[a:b], self.body[a:b], self.depth[a:b] = q, qd, foot, body, depth
        self.work[a:b], self.tension[a - 1:b - 1] = work, tension
        for column, values in zip(self.derived, derived, strict=True):
            column[a:b] = values
        self.n = b - 1

    def start(self, q: tuple, qd: tuple) -> None:
        self.n = 0  # steps done
        self.q[0], self.qd[0], self.work[0] = q, qd, 0.0
        self.liftoff: int | None = None  # first state off the ground while the wire pulled
        self.broken = False  # the wire degenerated at state n: no step after it

    def stance(self) -> bool:
        return self.liftoff is None


class StepLogs:
    """`count` StepLogs (`logs`) whose arrays are the rows of shared ones (count x rows x ...): a loop
    that advances many runs a block at a time (pipeline/sim/native.py) writes the block of all of them
    with one assignment per field instead of one call per run."""

    def __init__(self, count: int, max_steps: int, logs: bool = True):
        shape = (count, max_steps + 1)
        self.capacity = max_steps
        self.q, self.qd = np.zeros((*shape, 6)), np.zeros((*shape, 6))
        self.foot, self.body = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool)
        self.depth, self.work, self.tension = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        self.derived = Derived(*(np.zeros(shape) for _ in range(5)), np.zeros(shape, dtype=bool))
        self.logs = [StepLog(max_steps, self, i) for i in range(count)] if logs else []

    def write(self, which: list[int], n: np.ndarray, kept: np.ndarray, q: np.ndarray, qd: np.ndarray,
              foot: np.ndarray, body: np.ndarray, depth: np.ndarray, work: np.ndarray, tension: np.ndarray,
              derived: Derived) -> None:
        """`StepLog.write` of one m-step block (k x m arrays) for each of the k logs `which`, whose states
        so far are `n`, of which the first `kept` states stay: their `n` advance by `kept`. The states
        after those are written too (one assignment per field is cheaper than cutting rows), beyond the
        log's n, where the next block overwrites them and no rule looks."""
        m, rows = q.shape[1], self.q.shape[1]
        at = ((np.asarray(which) * rows + n)[:, None] + np.arange(1, m + 1)).ravel()  # flat indices: fastest
        for array, values in ((self.q, q), (self.qd, qd), (self.foot, foot), (self.body, body), (self.depth, depth),
                             (self.work, work), *zip(self.derived, derived, strict=True)):
            wide = array.ndim == 3
            flat = array.reshape(len(array) * rows, -1) if wide else array.reshape(-1)
            flat[at] = values.reshape(len(at), -1) if wide else values.reshape(-1)
        self.tension.reshape(-1)[at - 1] = tension.reshape(-1)
        for i, done in zip(which, (n + kept).tolist(), strict=True):
            self.logs[i].n = done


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
    """The rules of one run specification's robot, timestep and limits (pipeline.sim.spec.Limits)."""

    def __init__(self, spec: RunSpec):
        robot, dt, limits = spec.robot, spec.dt, spec.limits
        self.robot, self.gravity, self.dt = robot, spec.physics.gravity, dt
        self.early_stop = limits.early_stop
        self.tolerance = limits.contact_distance
        self.threshold = limits.height_threshold
        self.settle_energy = 0.5 * robot.mass * limits.settle_speed**2
        self.settle_steps = max(1, round(limits.settle_time / dt))
        self.max_steps = round(limits.max_time / dt)
        self.timeout_steps = round(limits.liftoff_timeout / dt)
        self.timeout = limits.liftoff_timeout
        self.max_speed = limits.unstable_speed
        self.max_rate = limits.unstable_speed / robot.lengths[3]  # [rad/s] a foot tip faster than unstable_speed
        self.max_depth = limits.unstable_penetration
        self._speed_limits = np.array([self.max_speed] * 2 + [self.max_rate] * 4)  # over qd's six rates

    @staticmethod
    def key(spec: RunSpec) -> tuple:
        """What `Rules(spec)` depends on: runs with equal keys share one Rules."""
        return (spec.robot, spec.dt, spec.physics.gravity, spec.limits)

    def derive(self, q: np.ndarray, qd: np.ndarray, depth: np.ndarray, place: Placement | None = None) -> Derived:
        """The `Derived` fields of states (q, qd of any leading shape with a last axis of 6; `place`:
        `Robot.place` of the flattened q, if already computed)."""
        shape = q.shape[:-1]
        place = self.robot.place(q.reshape(-1, 6)) if place is None else place
        heel, toe, com = self.robot.heights_of(place)
        kinetic, potential = self.robot.energies(place, qd.reshape(-1, 6), self.gravity)
        # elementwise, then one reduction: numpy's reductions over an axis of 2..6 cost more than the tests
        with np.errstate(invalid="ignore"):
            fine = np.isfinite(q) & np.isfinite(qd) & (np.abs(qd) <= self._speed_limits)
            unstable = ~fine.all(axis=-1) | (depth > self.max_depth)
        return Derived(*(v.reshape(shape) for v in (heel, toe, com, kinetic, potential)), unstable)

    def may_stop(self, log: StepLog, since: int) -> bool:
        """Cheap test whether a rule can fire at a state in since+1..n; False means none can."""
        a, b = since + 1, log.n + 1
        return log.broken or bool(self.may_stop_rows(
            log.foot[None, a:b], log.body[None, a:b], log.derived.unstable[None, a:b], np.array([a]),
            np.array([-1 if log.liftoff is None else log.liftoff]), np.array([log.n]))[0])

    def may_stop_rows(self, foot: np.ndarray, body: np.ndarray, unstable: np.ndarray, first: np.ndarray,
                      liftoff: np.ndarray, n: np.ndarray) -> np.ndarray:
        """`may_stop` for k runs at once: row i of the (k x m) arrays holds states first[i]..n[i] of run i,
        liftoff[i] is its lift-off state (-1: none yet)."""
        lo = liftoff[:, None]
        touch = foot & (lo >= 0) & (first[:, None] + np.arange(foot.shape[1]) > lo)
        timeout = self.early_stop & ((liftoff < 0) | (liftoff > self.timeout_steps)) & (n >= self.timeout_steps)
        return (n >= self.max_steps) | body.any(axis=1) | touch.any(axis=1) | timeout | unstable.any(axis=1)

    def stop(self, log: StepLog) -> Stop | None:
        """The first state in 1..n at which a rule ends the run, or None if the run goes on."""
        n, lo = log.n, log.liftoff
        # candidates (state, precedence, reason); at equal states the earlier rule wins
        found: list[tuple[int, int, str]] = []
        first = _first(log.derived.unstable[1:n + 1])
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
            rows = slice(1, touchdown + 1)
            if min(log.derived.heel[rows].max(), log.derived.toe[rows].max()) <= self.threshold:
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

    @functools.lru_cache(maxsize=4)  # noqa: B019 (a few Rules per process; every run starts in the crouch)
    def _energy(self, q: tuple, qd: tuple) -> float:
        return sum(self.robot.mechanical_energy(q, qd, self.gravity))

    def _settled(self, log: StepLog, touchdown: int, n: int) -> int | None:
        """First state at which the foot alone has touched with little kinetic energy for settle_steps
        states in a row, counting from the touch-down on."""
        rows = slice(touchdown, n + 1)
        calm = log.foot[rows] & (log.derived.kinetic[rows] < self.settle_energy)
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
        derived = log.derived
        if last >= 1:
            heel, toe, com = (float(h[1:last + 1].max()) for h in (derived.heel, derived.toe, derived.com))
        else:
            heel = toe = com = -math.inf
        lifted = lo is not None
        at = lo if lifted else k  # the energy budget at lift-off, else at the end
        if at > 0:
            kinetic, potential = float(derived.kinetic[at]), float(derived.potential[at])
        else:  # stopped before the first step (a wire degenerate at the start)
            kinetic, potential = robot.mechanical_energy(tuple(log.q[0]), tuple(log.qd[0]), self.gravity)
        e0 = self._energy(tuple(log.q[0]), tuple(log.qd[0]))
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


def landing_margin(robot: Robot, log: StepLog, stop: Stop) -> float:
    """How close the landing came to a fall [mm]: the smallest clearance above the ground of the links
    whose contact is a fall (`Robot.fall`, by default trunk, actuator, thigh and shank; `Robot.clearances`,
    the exact box-plane distance; +inf if no link counts) over the states from
    the touch-down (or, for a fall before any touch-down, at the fall) to the stop. A fall gives at
    most `contact_distance`; NaN without touch-down or fall. Not an `Outcome` field: the outcome tables
    keep their columns; ensembles read it through `Jumper.run_specs(..., observe=...)`."""
    start = stop.touchdown if stop.touchdown is not None else (stop.k if stop.fell else None)
    if start is None:
        return math.nan
    last = stop.k - 1 if stop.reason == "unstable" else stop.k
    if last < start:
        return math.nan
    body = robot.clearances(robot.place(log.q[start:last + 1]))[1]
    return float(body.min()) / MM


def _first(flags: np.ndarray) -> int | None:
    """Index of the first True, or None."""
    i = int(np.argmax(flags)) if len(flags) else 0
    return i if len(flags) and flags[i] else None
