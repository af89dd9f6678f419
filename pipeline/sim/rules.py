"""The outcome rules of `conf/outcome`, applied to a recorded stretch of a jump all at once.

The loops only record states and contacts into a `StepLog`; the rules look at whole blocks, which gives
exactly the outcome of checking after every step (the run is cut at the first state where a rule fires).
Each rule is one row of `RULES`: its stop reason, its category, its words and its tests. Per state, the
first rule of the table that fires ends the run: unstable (non-finite, absurd speed or penetration), fell
(a link of `outcome.fall_links` in contact), touch-down with the height not above the threshold, landed and
settled, no lift-off by `liftoff_timeout`, the wire degenerate, max_time; without early stopping only the
blow-up, the fall, the wire and max_time end a run.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from pipeline.model.robot import MM, Placement, Robot
from pipeline.sim.outcome import CATEGORIES, FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNFINISHED, UNSTABLE, Outcome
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


class StopReason(StrEnum):
    """Why a run ended: one member per row of `RULES`. A str enum, so a member equals its string and the
    outcome tables, caches and reference tables hold the same strings as ever."""

    UNSTABLE = "unstable"
    FELL = "fell"
    TOUCHDOWN_BELOW_THRESHOLD = "touchdown_below_threshold"
    LANDED_SETTLED = "landed_settled"
    NO_LIFTOFF_TIMEOUT = "no_liftoff_timeout"
    DEGENERATE_WIRE_IN_MOTION = "degenerate_wire_in_motion"
    MAX_TIME = "max_time"


@dataclass(frozen=True)
class Stop:
    """Where a run ends: state index, the reason, and the events seen up to it."""

    k: int
    reason: StopReason
    unstable: bool  # the rule that ended it has the category UNSTABLE
    fell: bool  # ... the category FELL
    liftoff: int | None  # state index of lift-off, if it happened before the stop
    touchdown: int | None  # state index of the first touch-down after lift-off


class Rules:
    """The rules of one run specification's robot, timestep and limits (pipeline.sim.spec.Limits)."""

    def __init__(self, spec: RunSpec):
        robot, dt, limits = spec.robot, spec.dt, spec.limits
        self.robot, self.gravity, self.dt = robot, spec.physics.gravity, dt
        self.limits = limits  # as given, for a rule's own (SI units); the rules' own below, in steps and joules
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
        return bool(self.may_stop_rows(
            log.foot[None, a:b], log.body[None, a:b], log.derived.unstable[None, a:b], np.array([a]),
            np.array([-1 if log.liftoff is None else log.liftoff]), np.array([log.n]), log.broken)[0])

    def may_stop_rows(self, foot: np.ndarray, body: np.ndarray, unstable: np.ndarray, first: np.ndarray,
                      liftoff: np.ndarray, n: np.ndarray, broken: np.ndarray | bool = False) -> np.ndarray:
        """`may_stop` for k runs at once: row i of the (k x m) arrays holds states first[i]..n[i] of run i,
        liftoff[i] is its lift-off state (-1: none yet), broken[i] its wire degenerate at n[i]. The cheap
        tests of the table's rules, or-ed: those per state first, then reduced over the states once (a
        reduction over a short axis costs more than the tests); a test shared by several rules runs once."""
        block = Block(foot, body, unstable, first, liftoff, n, broken)
        states, runs = None, False
        for test in _CHEAP_TESTS:
            flags = test(self, block)
            if getattr(flags, "ndim", 0) == 2:
                states = flags if states is None else states | flags
            else:
                runs = runs | flags
        return runs | (np.zeros(len(first), dtype=bool) if states is None else states.any(axis=1))

    def stop(self, log: StepLog) -> Stop | None:
        """The first state in 1..n at which a rule ends the run, or None if the run goes on."""
        n, lo = log.n, log.liftoff
        touchdown = None
        if lo is not None:
            first = _first(log.foot[lo + 1:n + 1])
            touchdown = None if first is None else lo + 1 + first
        k, rule = -1, None  # at equal states the earlier rule of the table wins: only an earlier state replaces it
        for candidate in RULES:
            at = candidate.fires(self, log, touchdown)
            if at is not None and (rule is None or at < k):
                k, rule = at, candidate
        if rule is None:
            return None
        cut = k + 1 if rule.events_at_stop else k
        return Stop(k, rule.reason, rule.category == UNSTABLE, rule.category == FELL,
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
        ended = _BY_REASON[stop.reason]
        last = k if ended.heights_at_stop else k - 1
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
        return Outcome(
            category=self._category(ended, Verdict(stop, lifted, t_lo, height, touched)),
            stop_reason=str(stop.reason),  # a plain str in the tables
            lifted_off=lifted,
            t_liftoff=t_lo,
            max_heel=float(heel) / MM,
            max_toe=float(toe) / MM,
            height=float(height) / MM,
            max_com=float(com) / MM,
            touched_down=touched,
            t_touchdown=stop.touchdown * self.dt if touched else math.nan,
            fell=stop.fell,
            landed_upright=touched and not stop.fell and not ended.landing_unseen,
            t_end=k * self.dt,
            steps=k,
            wire_travel=travel / MM,
            wire_work=wire_work,
            tendon_work=float(log.work[at]),
            energy_gain=gain,
            spring_energy=spring,
            energy_excess=gain + spring - wire_work,
        )


    def _category(self, ended: Rule, verdict: Verdict) -> str:
        """The first category, in the order of CATEGORIES, one of whose rules holds for the run (`ended`: the
        rule that ended it)."""
        for rule in _BY_CATEGORY:
            if (rule is ended) if rule.holds is None else rule.holds(self, verdict):
                return rule.category
        raise LookupError(f"no rule's category holds for a run stopped by {ended.reason}")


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
    last = stop.k if _BY_REASON[stop.reason].heights_at_stop else stop.k - 1
    if last < start:
        return math.nan
    body = robot.clearances(robot.place(log.q[start:last + 1]))[1]
    return float(body.min()) / MM


def _first(flags: np.ndarray) -> int | None:
    """Index of the first True, or None."""
    i = int(flags.argmax()) if len(flags) else 0  # the method: np.argmax costs several times more on short arrays
    return i if len(flags) and flags[i] else None


# ----- the rules, one row each -------------------------------------------------------------------------------
class Block(NamedTuple):
    """What a rule's cheap test reads of one block of k runs (`Rules.may_stop_rows`)."""

    foot: np.ndarray  # (k x m) the foot in contact at states first..n
    body: np.ndarray  # (k x m) a fall link in contact
    unstable: np.ndarray  # (k x m) blown up
    first: np.ndarray  # (k,) the block's first state
    liftoff: np.ndarray  # (k,) lift-off state, -1: none yet
    n: np.ndarray  # (k,) the block's last state
    broken: np.ndarray | bool  # (k,) the wire degenerate at state n


class Verdict(NamedTuple):
    """What a rule's category test reads of a finished run (`Rules.outcome`)."""

    stop: Stop
    lifted: bool
    t_liftoff: float  # [s] NaN without lift-off
    height: float  # [m] min(max heel, max toe) up to the stop
    touched: bool  # touched down after lift-off


@dataclass(frozen=True, slots=True)
class Rule:
    """One outcome rule. Its row's place in `RULES` is its precedence: at one state the earlier row ends the
    run. The category is decided apart from the stop, in the order of CATEGORIES: the first category one of
    whose rules `holds` (a jump too low that then falls is too_low, stopped by the fall)."""

    reason: StopReason
    category: str  # a category of pipeline.sim.outcome
    words: str  # why the run ended, as `python -m pipeline.jump` says it
    # Cheap test, vectorised over a block of k runs: per state (k x m) or per run (k,), False where the rule
    # cannot fire in the block. Called per block for every run in flight, so numpy over whole arrays only; it
    # may say True where `fires` finds nothing.
    may: Callable[[Rules, Block], np.ndarray | bool]
    # The first state in 1..n at which the rule ends the run, or None: reads only states 1..n (the loops ask
    # after any block), given the first touch-down after lift-off (None: none yet).
    fires: Callable[[Rules, StepLog, int | None], int | None]
    # Whether the run is of this category; None: when this rule ended the run.
    holds: Callable[[Rules, Verdict], bool] | None = None
    heights_at_stop: bool = True  # the state it stops at counts for the heights (False: a blown-up state)
    events_at_stop: bool = True  # a lift-off or touch-down at that state counts (False: it blew up or fell)
    landing_unseen: str = ""  # why the landing is not observed when it ends the run ("": it is)
    end: str = ""  # what a picture calls the last state ("": "end (<reason>)")


def _first_state(flags: np.ndarray, n: int) -> int | None:
    """The first state in 1..n whose flag is True, or None."""
    first = _first(flags[1:n + 1])
    return None if first is None else first + 1


def _may_touch_down(rules: Rules, b: Block) -> np.ndarray:
    lo = b.liftoff[:, None]
    return b.foot & (lo >= 0) & (b.first[:, None] + np.arange(b.foot.shape[1]) > lo)


def _low_touchdown(rules: Rules, log: StepLog, touchdown: int | None) -> int | None:
    if touchdown is None or not rules.early_stop:
        return None
    rows = slice(1, touchdown + 1)
    return touchdown if min(log.derived.heel[rows].max(), log.derived.toe[rows].max()) <= rules.threshold else None


def _landed_settled(rules: Rules, log: StepLog, touchdown: int | None) -> int | None:
    # a touch-down not above the threshold is the row before's, at the touch-down: never later than settling
    return None if touchdown is None or not rules.early_stop else rules._settled(log, touchdown, log.n)


def _may_time_out(rules: Rules, b: Block) -> np.ndarray | bool:
    if not rules.early_stop:
        return False
    return ((b.liftoff < 0) | (b.liftoff > rules.timeout_steps)) & (b.n >= rules.timeout_steps)


def _timed_out(rules: Rules, log: StepLog, touchdown: int | None) -> int | None:
    lo, at = log.liftoff, rules.timeout_steps
    return at if rules.early_stop and (lo is None or lo > at) and log.n >= at else None


RULES: tuple[Rule, ...] = (
    Rule(StopReason.UNSTABLE, UNSTABLE, "the simulation blew up",
         lambda rules, b: b.unstable,
         lambda rules, log, touchdown: _first_state(log.derived.unstable, log.n),
         heights_at_stop=False, events_at_stop=False),
    Rule(StopReason.FELL, FELL, "a link other than the foot touched the ground",
         lambda rules, b: b.body,
         lambda rules, log, touchdown: _first_state(log.body, log.n),
         events_at_stop=False, end="fallen"),
    Rule(StopReason.TOUCHDOWN_BELOW_THRESHOLD, TOO_LOW, "the foot touched down below the threshold",
         _may_touch_down, _low_touchdown,
         lambda rules, v: v.height <= rules.threshold,
         landing_unseen="stopped at touch-down: too low whatever happens next"),
    Rule(StopReason.LANDED_SETTLED, SUCCESS, "it landed and came to rest",
         _may_touch_down, _landed_settled,
         lambda rules, v: True,  # the category of a run none of the others holds for
         end="settled"),
    Rule(StopReason.NO_LIFTOFF_TIMEOUT, NO_LIFTOFF, "no lift-off within outcome.liftoff_timeout",
         _may_time_out, _timed_out,
         lambda rules, v: not v.lifted or v.t_liftoff > rules.timeout),
    Rule(StopReason.DEGENERATE_WIRE_IN_MOTION, UNSTABLE, "the wire passed through a joint axis",
         lambda rules, b: b.broken,
         lambda rules, log, touchdown: log.n if log.broken else None),
    Rule(StopReason.MAX_TIME, UNFINISHED, "sim.max_time was reached",
         lambda rules, b: b.n >= rules.max_steps,
         lambda rules, log, touchdown: log.n if log.n >= rules.max_steps else None,
         lambda rules, v: not v.touched),
)
_BY_REASON: dict[str, Rule] = {rule.reason: rule for rule in RULES}
_BY_CATEGORY = sorted(RULES, key=lambda rule: CATEGORIES.index(rule.category))  # stable: table order within one
_CHEAP_TESTS = tuple(dict.fromkeys(rule.may for rule in RULES))  # a test shared by rules runs once per block


def rule_of(reason: str) -> Rule | None:
    """The rule whose stop reason is `reason` (a plain string too, as the tables hold it), or None (a run not
    simulated has a reason of its own)."""
    return _BY_REASON.get(reason)
