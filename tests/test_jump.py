"""One jump: determinism, early stopping, the energy audit and the stance/flight torque switch."""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys

import numpy as np
import pytest

from pipeline.config import DesignConfig
from pipeline.model.paper import CLUSTER_MEANS
from pipeline.sim.jumper import Jumper, simulate
from pipeline.sim.outcome import DEGENERATE, SUCCESS, Outcome
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config, jump_spec

CLUSTERS = {k: DesignConfig(*mean) for k, mean in CLUSTER_MEANS.items()}  # Table 2 means


def grid_sample(n: int, seed: int) -> list[DesignConfig]:
    """Designs drawn from the paper's 1.5 mm grid (Section 3.1)."""
    rng = random.Random(seed)
    axis = [i * 1.5 for i in range(21)]
    return [DesignConfig(rng.choice(axis), -125 + rng.choice(axis), -15 + rng.choice(axis),
                         -238.75 + rng.choice(axis)) for _ in range(n)]


def rows(outcomes: list[Outcome]) -> list[dict]:
    return [o.as_row() for o in outcomes]


def test_history_does_not_leak():
    """A design's outcome is bit-identical whatever the client simulated before it."""
    cfg = jump_config()
    # two designs that never lift off, back to back: they sit on the same contact points for 0.5 s,
    # which is what a surviving contact manifold would carry over
    resting = [DesignConfig(15.0, -125.0, -15.0, -238.75), DesignConfig(15.0, -125.0, 15.0, -238.75)]
    designs = [*CLUSTERS.values(), *grid_sample(4, seed=3), *resting]
    fresh = []
    for d in designs:
        fresh.append(simulate(run_spec(cfg, d))[0].as_row())
    jumper = Jumper(run_spec(cfg))
    try:
        forward = [jumper.run(d)[0].as_row() for d in designs]
        backward = [jumper.run(d)[0].as_row() for d in reversed(designs)]
    finally:
        jumper.close()
    assert [row["category"] for row in fresh[-2:]] == ["no_liftoff", "no_liftoff"]
    assert json.dumps(forward) == json.dumps(fresh)
    assert json.dumps(backward[::-1]) == json.dumps(fresh)


def test_deterministic_across_processes():
    code = ("import json; from tests.conftest import jump_config; from pipeline.sim.jumper import simulate; "
            "from pipeline.sim.spec import run_spec; print(json.dumps(simulate(run_spec(jump_config()))[0].as_row()))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
            for _ in range(2)]
    here = json.dumps(simulate(jump_spec())[0].as_row())
    assert runs[0].strip().splitlines()[-1] == runs[1].strip().splitlines()[-1] == here


def test_early_stop_agrees_with_full_length_runs():
    """>= 100 designs over the paper's grid: stopping once decided changes no outcome."""
    designs = grid_sample(100, seed=11) + list(CLUSTERS.values())
    outcomes = {}
    for early in (True, False):
        jumper = Jumper(jump_spec(f"sim.early_stop={early}"))
        try:
            outcomes[early] = [jumper.run(d)[0] for d in designs]
        finally:
            jumper.close()
    categories = {o.category for o in outcomes[True]}
    assert len(categories) >= 3, categories  # the sample must exercise several stop rules
    for early, full in zip(outcomes[True], outcomes[False], strict=True):
        assert full.steps == round(2.0 / 0.001) or full.category == "unstable" or full.stop_reason == "fell"
        assert (early.category, early.lifted_off) == (full.category, full.lifted_off)
        if early.lifted_off:
            assert early.t_liftoff == full.t_liftoff
            assert early.energy_excess == full.energy_excess
        if early.category == SUCCESS:
            assert early.height == full.height


@pytest.mark.parametrize("cluster", sorted(CLUSTERS))
def test_energy_within_wire_work_at_small_dt(cluster):
    """At dt = 0.1 ms no cluster mean gains more than 2 % beyond T x shortening."""
    outcome, _ = simulate(jump_spec("sim.dt=0.0001").with_design(CLUSTERS[cluster]))
    assert outcome.lifted_off
    assert outcome.wire_work > 0.1  # the wire delivered real work (J), so the bound is meaningful
    assert outcome.energy_excess <= 0.02 * outcome.wire_work


def test_energy_audit_sees_non_conservative_torques():
    """The audit is not a check that cannot fail: Eq. (1) with flipped sign is not -T dL/dtheta, so
    the torques' work differs from T x shortening and the robot ends up with energy the wire never gave."""
    outcome, _ = simulate(jump_spec("tendon=eq1_flipped").with_design(CLUSTERS[1]))
    assert outcome.energy_excess > 0.05 * outcome.wire_work
    assert abs(outcome.tendon_work - outcome.wire_work) > 0.05 * outcome.wire_work


def test_energy_never_exceeds_wire_work_on_grid_sample():
    """Over a grid sample at the default dt and at dt/4, gains beyond the wire's work stay below 2 %
    of it (what is left is dissipation in stops, impacts and friction: excess < 0)."""
    for dt in (0.001, 0.00025):
        jumper = Jumper(jump_spec(f"sim.dt={dt}"))
        try:
            outcomes = [jumper.run(d)[0] for d in grid_sample(20, seed=7)]
        finally:
            jumper.close()
        for o in outcomes:
            if o.category != DEGENERATE:
                assert o.energy_excess <= 0.02 * max(o.wire_work, 0.0) + 1e-3


@pytest.mark.parametrize("sim", ["pybullet", "mujoco"])  # the Python loop, and MuJoCo's native wire
def test_tension_only_in_stance_and_within_stroke(sim):
    if sim == "mujoco":
        pytest.importorskip("mujoco")
    outcome, traj = simulate(jump_spec(f"sim={sim}").with_design(CLUSTERS[1]), record=True)
    arrays = traj.arrays()
    assert outcome.lifted_off
    after = arrays["t"] >= outcome.t_liftoff
    assert (arrays["tension"][after] == 0).all() and (arrays["tension"][~after] == 10.0).all()

    stroke = 5.0  # mm, shorter than the ~30 mm the wire travels before lift-off
    outcome, traj = simulate(jump_spec(f"sim={sim}", "actuator.stroke_limit=true", f"actuator.stroke={stroke}")
                             .with_design(CLUSTERS[1]), record=True)
    arrays = traj.arrays()
    shortening = (arrays["wire_length"][0] - arrays["wire_length"]) * 1e3  # at each step's start
    tension, n = arrays["tension"], len(arrays["tension"]) - 1
    start, end = shortening[:n], shortening[1:]
    inside = np.maximum(start, end) < stroke - 0.05  # the whole step within the stroke
    beyond = np.minimum(start, end) > stroke + 0.05  # the whole step beyond it: the wire slack
    assert inside.any() and beyond.any()
    assert (tension[:n][inside] == 10.0).all() and (tension[:n][beyond] == 0.0).all()
    assert ((tension > 0) & (tension < 10.0)).any()  # the step that crosses the stroke's end pulls for a share of it
    assert outcome.wire_work == pytest.approx(10.0 * stroke * 1e-3)


@pytest.mark.parametrize("sim", ["pybullet", "mujoco"])
@pytest.mark.parametrize("dt, within", [(0.001, 0.05), (0.00025, 0.01)])
def test_the_wire_never_works_beyond_its_stroke(sim, dt, within):
    """The applied wire torques' work (their sum tau . dtheta over the steps) is T x stroke, as a cylinder's,
    up to the step's own error (a torque held over a step at push-off speed): a step that crosses the stroke's
    end at several mm per step pulls for its share of the travel only. Deciding by the step's start alone gave
    25 % more at dt and 4 % more at dt/4 for this robot."""
    if sim == "mujoco":
        pytest.importorskip("mujoco")
    spec = jump_spec(f"sim={sim}", "+optimized=builder", "actuator.stroke_limit=true", "actuator.tension=19.8",
                     f"sim.dt={dt}")
    outcome, _ = simulate(spec)
    assert outcome.lifted_off and outcome.wire_travel > 30.0  # beyond the 30 mm stroke, at speed
    assert outcome.wire_work == pytest.approx(19.8 * 0.030)
    assert outcome.tendon_work == pytest.approx(outcome.wire_work, rel=within)


def test_degenerate_design_is_an_outcome_not_a_crash():
    outcome, _ = simulate(jump_spec().with_design(DesignConfig(0.0, -125.0, 3.0, -220.0)))
    assert outcome.category == DEGENERATE and "joint axis" in outcome.stop_reason
    assert outcome.steps == 0 and math.isnan(outcome.height)


def test_the_block_of_a_jump_too_low_that_tips_over_does_not_call_it_a_fall():
    """A jump below the threshold that then touches the ground with a link is too_low, and its outcome block
    says so instead of 'fell: yes'; a fall above the threshold still reads 'fell: yes'."""
    from pipeline.sim.describe import describe
    from pipeline.sim.outcome import TOO_LOW

    low = simulate(jump_spec("sim=mujoco", "design.x_h=0", "design.y_h=-110", "design.x_k=-15",
                             "design.y_k=-208.75"))[0]
    assert low.category == TOO_LOW and low.fell  # the case this test is about
    text = describe(low, 200.0, True)
    assert "fell: yes" not in text and "a link touched the ground after a jump too low" in text
    fallen = simulate(jump_spec("sim=mujoco", "design=cluster4"))[0]  # P4: above 200 mm, then falls in MuJoCo
    assert fallen.category == "fell" and "fell: yes" in describe(fallen, 200.0, True)
