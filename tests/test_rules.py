"""The outcome rules (pipeline/sim/rules.py, categories of pipeline/sim/outcome.py) on synthetic step logs:
one test per rule, per tie between two rules at one state, and per boundary (a height exactly at the
threshold, a lift-off after the timeout, the settle window, the blow-up limits). No engine runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.model.robot import MM
from pipeline.sim.outcome import FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNFINISHED, UNSTABLE
from pipeline.sim.rules import Rules, StepLog, Stop, landing_margin
from pipeline.sim.spec import RunSpec
from tests.conftest import jump_spec

HIGH, LOW = 0.25, 0.15  # [m] heel and toe heights of a jump above and below the 200 mm threshold


@pytest.fixture(scope="module")
def spec() -> RunSpec:
    return jump_spec()  # 1 ms, 2 s at most, threshold 200 mm, timeout 0.5 s, settle 0.1 s


@pytest.fixture
def rules(spec) -> Rules:
    return Rules(spec)  # built per test: each test is one that builds it (mutation testing maps tests so)


def test_the_limits_in_steps_energies_and_rates(rules):
    """conf/outcome/paper.yaml and conf/sim at 1 ms, as the rules count them."""
    robot = rules.robot
    assert (rules.timeout_steps, rules.settle_steps, rules.max_steps) == (500, 100, 2000)
    assert rules.settle_energy == pytest.approx(0.5 * robot.mass * 0.02**2, rel=1e-15)
    assert (rules.tolerance, rules.threshold, rules.max_depth, rules.max_speed) == pytest.approx(
        (0.5e-3, 0.2, 10e-3, 50.0), rel=1e-15)
    assert rules.max_rate == pytest.approx(50.0 / robot.lengths[3], rel=1e-15)
    assert rules._speed_limits.tolist() == [50.0, 50.0, *[rules.max_rate] * 4]
    assert rules.early_stop and rules.timeout == 0.5


def log_of(rules: Rules, n: int, *, liftoff: int | None = None, foot: tuple[int, int] | None = None,
           touchdown: int | None = None, height: float = HIGH, calm: bool = True) -> StepLog:
    """A log of n steps standing in the crouch: the foot on the ground up to `liftoff` (or over the states
    `foot` = [a, b)) and again from `touchdown` on; heel and toe reach `height` in the air; every state's
    kinetic energy below the settle energy if `calm`."""
    log = StepLog(rules.max_steps)
    log.start(tuple(rules.robot.crouch_pose()), (0.0,) * 6)
    log.n = n
    rows = slice(0, n + 1)
    log.q[rows] = rules.robot.crouch_pose()
    states = np.arange(n + 1)
    if foot is not None:
        down = (states >= foot[0]) & (states < foot[1])
    else:
        down = states < (n + 1 if liftoff is None else liftoff)
    if touchdown is not None:
        down |= states >= touchdown
    log.foot[rows] = down
    log.liftoff = liftoff
    air = (~down).astype(float)
    log.derived.heel[rows] = log.derived.toe[rows] = height * air
    log.derived.kinetic[rows] = (0.1 if calm else 10.0) * rules.settle_energy
    return log


def decided(rules: Rules, log: StepLog) -> tuple[str | None, int | None, str | None]:
    """(stop reason, stop state, category); a stop implies `may_stop` (the loops look only then)."""
    stop = rules.stop(log)
    if stop is None:
        return None, None, None
    assert rules.may_stop(log, 0)
    outcome = rules.outcome(log, stop, lambda theta: 0.0, math.inf, 10.0)
    return stop.reason, stop.k, outcome.category


def test_a_run_still_standing_before_the_timeout_goes_on(rules):
    log = log_of(rules, rules.timeout_steps - 1)
    assert rules.stop(log) is None and not rules.may_stop(log, 0)


def test_no_lift_off_by_the_timeout(rules):
    assert decided(rules, log_of(rules, rules.timeout_steps)) == ("no_liftoff_timeout", rules.timeout_steps,
                                                                   NO_LIFTOFF)


def test_a_lift_off_after_the_timeout_is_no_lift_off(rules):
    """The foot leaves the ground one step after the timeout: stopped at the timeout, no lift-off."""
    late = rules.timeout_steps + 1
    log = log_of(rules, late + 10, liftoff=late)
    assert decided(rules, log) == ("no_liftoff_timeout", rules.timeout_steps, NO_LIFTOFF)
    assert rules.stop(log).liftoff is None


def test_a_lift_off_at_the_timeout_counts(rules):
    at = rules.timeout_steps
    log = log_of(rules, at + 100, liftoff=at, touchdown=at + 100, height=LOW)
    assert decided(rules, log) == ("touchdown_below_threshold", at + 100, TOO_LOW)
    assert rules.stop(log).liftoff == at


def test_touch_down_below_the_threshold(rules):
    assert decided(rules, log_of(rules, 300, liftoff=50, touchdown=300, height=LOW)) == (
        "touchdown_below_threshold", 300, TOO_LOW)


@pytest.mark.parametrize(("above", "reason", "category"), [
    (0.0, "touchdown_below_threshold", TOO_LOW),  # exactly at the threshold: not above it
    (1e-12, "landed_settled", SUCCESS),
])
def test_a_height_exactly_at_the_threshold_is_not_above_it(rules, above, reason, category):
    log = log_of(rules, 500, liftoff=50, touchdown=300, height=rules.threshold + above)
    assert decided(rules, log)[::2] == (reason, category)


def test_the_height_is_the_lower_of_heel_and_toe(rules):
    log = log_of(rules, 500, liftoff=50, touchdown=300)
    log.derived.toe[100] = LOW  # the toe's highest point below the threshold, the heel's above
    log.derived.toe[1:301] = np.minimum(log.derived.toe[1:301], LOW)
    assert decided(rules, log)[::2] == ("touchdown_below_threshold", TOO_LOW)


def test_landed_and_settled_after_the_settle_window(rules):
    """Calm from the touch-down on: settled at the window's last state, touch-down + settle_steps - 1."""
    log = log_of(rules, 1000, liftoff=50, touchdown=300)
    assert decided(rules, log) == ("landed_settled", 300 + rules.settle_steps - 1, SUCCESS)


def test_the_settle_window_restarts_after_a_state_that_is_not_calm(rules):
    m = rules.settle_steps
    log = log_of(rules, 1000, liftoff=50, touchdown=300)
    log.derived.kinetic[300 + m - 1] = rules.settle_energy  # not below it: the window's last state breaks it
    assert decided(rules, log) == ("landed_settled", 300 + m - 1 + m, SUCCESS)


def test_one_state_short_of_the_settle_window_is_not_settled_and_its_last_state_is(rules):
    end = 300 + rules.settle_steps - 1
    log = log_of(rules, end, liftoff=50, touchdown=300)
    log.n = end - 1
    assert rules.stop(log) is None
    log.n = end
    assert decided(rules, log) == ("landed_settled", end, SUCCESS)


def test_calm_states_never_m_in_a_row_do_not_settle(rules):
    m = rules.settle_steps
    log = log_of(rules, 300 + 3 * m, liftoff=50, touchdown=300)
    log.foot[300 + m // 2:300 + 3 * m:m // 2] = False  # a bounce every half window
    assert rules.stop(log) is None


def test_states_beyond_the_log_are_never_read(rules):
    """A reused log holds a previous run's states beyond n: calm, on the ground, fallen, blown up."""
    n = 300 + rules.settle_steps - 2
    log = log_of(rules, rules.max_steps - 1, liftoff=50, touchdown=300)
    log.body[n + 1:], log.derived.unstable[n + 1:] = True, True
    log.n = n
    assert rules.stop(log) is None


def test_a_bounce_breaks_the_window_as_the_foot_leaves(rules):
    m = rules.settle_steps
    log = log_of(rules, 1000, liftoff=50, touchdown=300)
    log.foot[310] = False  # a bounce off the ground
    assert decided(rules, log) == ("landed_settled", 311 + m - 1, SUCCESS)


def test_still_in_the_air_at_max_time_is_unfinished(rules):
    n = rules.max_steps
    assert decided(rules, log_of(rules, n, liftoff=50)) == ("max_time", n, UNFINISHED)


def test_a_fall_before_lift_off_is_no_lift_off(rules):
    log = log_of(rules, 40)
    log.body[40] = True
    assert decided(rules, log) == ("fell", 40, NO_LIFTOFF)


def test_a_fall_after_a_high_jump_is_a_fall(rules):
    log = log_of(rules, 400, liftoff=50, touchdown=300)
    log.body[305] = True  # before it settles
    assert decided(rules, log) == ("fell", 305, FELL)


def test_a_fall_after_a_low_jump_is_too_low(rules):
    """Without early stopping the too-low touch-down does not end the run; the fall that follows does, and
    the category stays too_low (a run's category and its stop reason are decided apart)."""
    log = log_of(rules, 400, liftoff=50, touchdown=300, height=LOW)
    log.body[350] = True
    lazy = Rules(jump_spec("sim.early_stop=false"))
    assert decided(lazy, log) == ("fell", 350, TOO_LOW)


def test_unstable_state_ends_the_run_and_does_not_count(rules):
    """A blow-up at state 200 in the air: its height (absurd) is not the jump's, the state before it is."""
    log = log_of(rules, 250, liftoff=50)
    log.derived.unstable[200] = True
    log.derived.heel[200] = log.derived.toe[200] = 50.0
    log.derived.heel[199] = log.derived.toe[199] = 0.3
    stop = rules.stop(log)
    outcome = rules.outcome(log, stop, lambda theta: 0.0, math.inf, 10.0)
    assert (stop.reason, stop.k, outcome.category) == ("unstable", 200, UNSTABLE)
    assert outcome.height == pytest.approx(300.0)


def test_the_stop_state_itself_counts_for_the_height(rules):
    n = rules.max_steps
    log = log_of(rules, n, liftoff=50)
    log.derived.heel[n] = log.derived.toe[n] = 0.3
    assert rules.outcome(log, rules.stop(log), lambda theta: 0.0, math.inf, 10.0).height == pytest.approx(300.0)


def test_may_stop_for_several_runs_says_which(rules):
    """Three runs side by side (the native loop's rows): only the fallen, the touched-down and the blown-up."""
    m = 5
    foot, body, unstable = np.zeros((4, m), bool), np.zeros((4, m), bool), np.zeros((4, m), bool)
    body[0, 2], foot[1, 3], unstable[2, 4] = True, True, True
    first, n = np.full(4, 100), np.full(4, 104)
    liftoff = np.array([-1, 101, 101, 101])
    assert rules.may_stop_rows(foot, body, unstable, first, liftoff, n).tolist() == [True, True, True, False]


def test_the_landing_margin_is_the_least_clearance_of_the_fall_links_from_touch_down_to_the_stop(rules):
    """The crouch raised by 1 mm over states 300..310, lowest at 305: the margin is the fall links' clearance
    there; NaN without touch-down or fall; a blown-up last state is left out."""
    robot = rules.robot
    log = log_of(rules, 400, liftoff=50, touchdown=300)
    lift = np.full(401, 0.05)
    lift[300:311] = 0.001 * (1 + np.abs(np.arange(300, 311) - 305))
    log.q[:401, 1] += lift
    fall = robot.clearances(robot.place(log.q[:401]))[1]
    stop = Stop(310, "landed_settled", False, False, 50, 300)
    assert landing_margin(robot, log, stop) == pytest.approx(fall[305] / MM, rel=1e-12)
    assert fall[305] == fall[300:311].min() < fall[299]
    assert math.isnan(landing_margin(robot, log, Stop(310, "max_time", False, False, 50, None)))
    fallen = Stop(305, "fell", False, True, 50, None)  # a fall before any touch-down: at the fall
    assert landing_margin(robot, log, fallen) == pytest.approx(fall[305] / MM, rel=1e-12)
    blown = Stop(305, "unstable", True, False, 50, 300)  # the blown-up state 305 is left out
    assert landing_margin(robot, log, blown) == pytest.approx(fall[300:305].min() / MM, rel=1e-12)
    assert math.isnan(landing_margin(robot, log, Stop(300, "unstable", True, False, 50, 300)))


def test_a_degenerate_wire_in_motion_is_unstable(rules):
    log = log_of(rules, 30)
    log.broken = True
    assert decided(rules, log) == ("degenerate_wire_in_motion", 30, UNSTABLE)


@pytest.mark.parametrize(("first", "second"), [("unstable", "fell"), ("unstable", "touchdown"),
                                               ("fell", "touchdown")])
def test_at_one_state_the_earlier_rule_wins(rules, first, second):
    """Two rules at state 300 (the touch-down after a low jump): unstable before fell before touch-down."""
    log = log_of(rules, 300, liftoff=50, touchdown=300, height=LOW)
    if "unstable" in (first, second):
        log.derived.unstable[300] = True
    if "fell" in (first, second):
        log.body[300] = True
    assert (rules.stop(log).reason, rules.stop(log).k) == (first, 300)


def test_a_fall_at_the_settling_state_wins(rules):
    k = 300 + rules.settle_steps - 1
    log = log_of(rules, k, liftoff=50, touchdown=300)
    log.body[k] = True
    assert decided(rules, log) == ("fell", k, FELL)


def test_a_degenerate_wire_at_max_time_wins_over_max_time(rules):
    n = rules.max_steps
    log = log_of(rules, n, liftoff=50)
    log.broken = True
    assert decided(rules, log) == ("degenerate_wire_in_motion", n, UNSTABLE)


def test_unstable_at_max_time_wins_over_max_time(rules):
    n = rules.max_steps
    log = log_of(rules, n, liftoff=50)
    log.derived.unstable[n] = True
    assert decided(rules, log)[::2] == ("unstable", UNSTABLE)


def test_the_timeout_wins_over_a_later_fall_and_an_earlier_fall_over_the_timeout(rules):
    at = rules.timeout_steps
    log = log_of(rules, at + 5)
    log.body[at + 5] = True
    assert decided(rules, log)[:2] == ("no_liftoff_timeout", at)
    log.body[at] = True  # a fall at the timeout's own state: the fall (the earlier rule)
    assert decided(rules, log) == ("fell", at, NO_LIFTOFF)


def test_without_early_stopping_only_a_blow_up_a_fall_or_max_time_end_a_run(rules):
    lazy = Rules(jump_spec("sim.early_stop=false"))
    n = lazy.max_steps
    assert decided(lazy, log_of(lazy, n)) == ("max_time", n, NO_LIFTOFF)
    assert decided(lazy, log_of(lazy, n, liftoff=50, touchdown=300)) == ("max_time", n, SUCCESS)
    assert decided(lazy, log_of(lazy, n, liftoff=50, touchdown=300, height=LOW)) == ("max_time", n, TOO_LOW)


def test_the_blow_up_limits(rules):
    """Unstable: a non-finite value, a speed above unstable_speed (a rate above it over the foot's length) or a
    penetration deeper than unstable_penetration; exactly at a limit is not."""
    q = np.tile(np.asarray(rules.robot.crouch_pose(), dtype=float), (6, 1))
    qd, depth = np.zeros((6, 6)), np.zeros(6)
    qd[1, 0] = rules.max_speed
    qd[2, 0] = np.nextafter(rules.max_speed, math.inf)
    qd[3, 4] = np.nextafter(rules.max_rate, math.inf)
    depth[4] = rules.max_depth
    depth[5] = np.nextafter(rules.max_depth, math.inf)
    q[0, 2] = math.nan
    assert rules.derive(q, qd, depth).unstable.tolist() == [True, False, True, True, False, True]
    block = rules.derive(q.reshape(2, 3, 6), qd.reshape(2, 3, 6), depth.reshape(2, 3))  # k runs x m states
    assert block.unstable.tolist() == [[True, False, True], [True, False, True]]
    flat = rules.derive(q[1:], qd[1:], depth[1:])
    assert np.array_equal(block.heel[:, 1:].ravel(), flat.heel[[0, 1, 3, 4]]) and block.heel.shape == (2, 3)


def test_every_field_of_the_outcome_row(rules):
    """A jump with lift-off at state 50 (joints 0.1, 0.2, 0.3 rad past the crouch), heel 260 mm and toe 240 mm
    high, CoM 300 mm, touch-down at 300 and settled: each field from the log, the wire and the tension."""
    robot, m = rules.robot, rules.settle_steps
    log = log_of(rules, 1000, liftoff=50, touchdown=300)
    log.derived.heel[1:300] *= 0.26 / HIGH
    log.derived.toe[1:300] *= 0.24 / HIGH
    log.derived.com[1:1001] = 0.3
    log.q[50, 3:] = np.asarray(robot.crouch) + [0.1, 0.2, 0.3]
    log.derived.kinetic[50], log.derived.potential[50] = 0.4, 0.7
    log.work[50] = 0.9
    log.qd[1, 3] = 5.0  # moving after the first step: the start's energy is the crouch's at rest
    stop = rules.stop(log)
    length = {tuple(robot.crouch): 0.2, tuple(log.q[50, 3:]): 0.17}  # the wire shortens 30 mm by lift-off
    o = rules.outcome(log, stop, lambda theta: length[tuple(theta)], 0.02, 10.0)
    e0 = sum(robot.mechanical_energy(tuple(log.q[0]), tuple(log.qd[0]), rules.gravity))
    spring = 0.5 * robot.kp * (0.1**2 + 0.2**2 + 0.3**2)
    assert (o.category, o.stop_reason, o.lifted_off, o.touched_down, o.fell, o.landed_upright) == (
        SUCCESS, "landed_settled", True, True, False, True)
    assert (o.t_liftoff, o.t_touchdown, o.t_end, o.steps) == pytest.approx((0.05, 0.3, (299 + m) * 1e-3, 299 + m))
    assert (o.max_heel, o.max_toe, o.height, o.max_com) == pytest.approx((260.0, 240.0, 240.0, 300.0))
    assert (o.wire_travel, o.wire_work, o.tendon_work) == pytest.approx((30.0, 10.0 * 0.02, 0.9))  # stroke 20 mm
    assert (o.energy_gain, o.spring_energy) == pytest.approx((0.4 + 0.7 - e0, spring))
    assert o.energy_excess == pytest.approx(0.4 + 0.7 - e0 + spring - 0.2)


def test_a_wire_degenerate_at_the_start_gives_the_crouch_s_energy_and_no_height(rules):
    log = log_of(rules, 0)
    log.broken = True
    log.qd[1, 3] = 5.0  # a state the run never reached
    stop = rules.stop(log)
    o = rules.outcome(log, stop, lambda theta: 0.2, math.inf, 10.0)
    assert (stop.reason, stop.k, o.category, o.steps) == ("degenerate_wire_in_motion", 0, UNSTABLE, 0)
    assert o.height == o.max_heel == o.max_com == -math.inf and math.isnan(o.t_liftoff)
    assert o.energy_gain == pytest.approx(0.0, abs=1e-12) and o.wire_travel == 0.0  # the crouch's own energy


def test_may_stop_looks_at_the_first_new_state_and_not_beyond_the_log(rules):
    log = log_of(rules, 100)
    log.body[101:] = True  # a previous run's states
    assert not rules.may_stop(log, 99)
    log.body[100] = True
    assert rules.may_stop(log, 99)


def test_a_fall_at_the_touch_down_state_is_no_touch_down_and_a_low_touch_down_is_one(rules):
    log = log_of(rules, 300, liftoff=50, touchdown=300)
    log.body[300] = True
    o = rules.outcome(log, rules.stop(log), lambda theta: 0.0, math.inf, 10.0)
    assert (o.category, o.touched_down, o.landed_upright) == (FELL, False, False) and math.isnan(o.t_touchdown)
    log.body[300], log.derived.unstable[300] = False, True  # blown up at the touch-down state: none either
    o = rules.outcome(log, rules.stop(log), lambda theta: 0.0, math.inf, 10.0)
    assert (o.category, o.touched_down) == (UNSTABLE, False)
    low = log_of(rules, 300, liftoff=50, touchdown=300, height=LOW)
    o = rules.outcome(low, rules.stop(low), lambda theta: 0.0, math.inf, 10.0)
    assert (o.category, o.touched_down, o.landed_upright, o.t_touchdown) == (TOO_LOW, True, False, 0.3)
    air = log_of(rules, rules.max_steps, liftoff=50)
    o = rules.outcome(air, rules.stop(air), lambda theta: 0.0, math.inf, 10.0)
    assert (o.category, o.touched_down, o.landed_upright, o.fell) == (UNFINISHED, False, False, False)


def test_the_timeout_wins_over_a_wire_degenerate_at_its_state(rules):
    log = log_of(rules, rules.timeout_steps)
    log.broken = True
    assert decided(rules, log)[:2] == ("no_liftoff_timeout", rules.timeout_steps)


def test_heights_after_the_touch_down_do_not_lift_a_low_jump_and_a_stale_touch_down_is_none(rules):
    log = log_of(rules, 300, liftoff=50, touchdown=300, height=LOW)
    log.derived.heel[301:305] = log.derived.toe[301:305] = HIGH  # beyond the stop (a previous run's states)
    assert decided(rules, log) == ("touchdown_below_threshold", 300, TOO_LOW)
    air = log_of(rules, 200, liftoff=50, height=LOW)
    air.foot[201] = True  # a previous run's state on the ground, beyond n
    assert rules.stop(air) is None


def test_a_fall_at_the_first_step_keeps_that_state_s_height_and_energy(rules):
    log = log_of(rules, 1)
    log.body[1] = True
    log.derived.heel[1], log.derived.toe[1] = 0.002, 0.001
    log.derived.kinetic[1], log.derived.potential[1] = 0.3, 0.2
    log.qd[1, 3] = 5.0  # the energy before the first step is the crouch's at rest (qd of state 0)
    o = rules.outcome(log, rules.stop(log), lambda theta: 0.0, math.inf, 10.0)
    e0 = sum(rules.robot.mechanical_energy(tuple(log.q[0]), (0.0,) * 6, rules.gravity))
    assert (o.category, o.height, o.energy_gain) == (NO_LIFTOFF, pytest.approx(1.0), pytest.approx(0.5 - e0))


def test_a_settle_time_shorter_than_two_steps_is_one_step():
    assert Rules(jump_spec("outcome.settle_time=0.001")).settle_steps == 1
