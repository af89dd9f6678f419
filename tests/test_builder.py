"""The builder's tolerances (`robust=builder`): link masses and crouch as factors of their own, the existing
members unchanged, and MuJoCo setting a member's masses and crouch per slot without a new model."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import RobustConfig
from pipeline.ensembles.factors import FACTORS, draws, member
from pipeline.sim.jumper import Jumper, simulate
from pipeline.sim.outcome import SUCCESS
from tests.conftest import jump_spec


def builder() -> RobustConfig:
    return OmegaConf.to_object(compose_config("pipeline", ["robust=builder"])).robust


def test_new_factors_leave_the_existing_members_as_they_were():
    rc = builder()
    old = [f for f in FACTORS if f.name not in ("masses", "crouch")]
    ours, before = draws(rc, 64), draws(rc, 64, old)
    assert set(ours) == {f.name for f in FACTORS} and set(before) == {f.name for f in old}
    assert all(np.array_equal(ours[name], before[name]) for name in before)
    default = OmegaConf.to_object(compose_config("pipeline", [])).robust
    assert set(draws(default, 8)) == set(before)  # not varied: no block drawn at all


def test_member_masses_and_crouch_stay_in_range_and_move_the_folding_stop():
    rc = builder()
    base = jump_spec("sim=mujoco", "+optimized=best")
    robot = base.robot
    u = draws(rc, 32)
    for j in range(32):
        r = member(base, u, j, rc).robot
        scale = np.array([a.mass / b.mass for a, b in zip(r.links, robot.links, strict=True)])
        assert (np.abs(scale - 1) <= rc.mass_rel + 1e-12).all()
        assert all(a.inertia / b.inertia == pytest.approx(s) and a.com == b.com
                   for a, b, s in zip(r.links, robot.links, scale, strict=True))
        d = np.degrees(np.subtract(r.crouch, robot.crouch))
        assert (np.abs(d) <= rc.crouch_tol + 1e-9).all()
        # folding stops: hip and ankle upper, knee lower (the crouch rests on them); the others stay
        assert r.stop_upper[0] == r.crouch[0] and r.stop_lower[1] == r.crouch[1] and r.stop_upper[2] == r.crouch[2]
        assert (r.stop_lower[0], r.stop_upper[1], r.stop_lower[2]) == (
            robot.stop_lower[0], robot.stop_upper[1], robot.stop_lower[2])
        assert r.frame() == robot.frame()  # one engine that sets them per slot
    spread = np.array([[a.mass for a in member(base, u, j, rc).robot.links] for j in range(32)])
    assert np.corrcoef(spread.T)[np.triu_indices(4, 1)].max() < 0.5  # each link on its own


def test_unit_variations_are_the_robot():
    robot = jump_spec("sim=mujoco").robot
    assert robot.with_link_masses([1.0] * 4) == robot and robot.with_crouch([0.0] * 3) == robot
    heavier = robot.with_link_masses([1.1, 1.0, 1.0, 1.0])
    assert heavier.mass == pytest.approx(robot.mass + 0.1 * robot.links[0].mass)
    assert heavier != robot and heavier.frame() == robot.frame()


def test_mujoco_sets_masses_and_crouch_per_slot_as_a_model_built_for_them():
    """Members with other masses and crouch stepped side by side in one native engine give the outcome
    rows of each member's robot compiled into a model of its own; a torque engine keys on the robot."""
    rc = replace(builder(), dt_factors=[1])
    base = jump_spec("sim=mujoco", "+optimized=best")
    u = draws(rc, 4)
    specs = [member(base, u, j, rc) for j in range(4)]
    assert len({s.robot for s in specs}) == 4
    jumper = Jumper(base)
    together = jumper.run_specs(specs)
    assert len(jumper._engines) == 1
    alone = [Jumper(s).run_specs([s])[0] for s in specs]
    for (a, _), (b, _) in zip(together, alone, strict=True):
        assert a.as_row() == b.as_row()
    assert specs[0].physics.engine_key(False) != specs[1].physics.engine_key(False)


def test_scaled_ranges():
    from pipeline.studies.margin.study import scaled

    rc = builder()
    assert scaled(rc, 1.0) == rc
    half = scaled(rc, 0.5)
    assert (half.pulley_tol, half.wire_end_tol, half.tension_rel, half.mass_rel, half.crouch_tol) == (
        0.5, 0.5, 0.05, 0.05, 0.5)
    assert half.friction == pytest.approx([0.6, 1.0]) and half.dt_factors == rc.dt_factors
    assert scaled(rc, 2.0).friction == pytest.approx([0.0, 1.6])  # clipped at 0


def test_margin_tables_from_known_members():
    """A factor that decides every run: halving it gains what the members within its half show, eta^2 of a
    flag that is a step function of the distance; p_low falls below p_min at the first scale it should."""
    import pandas as pd

    from pipeline.studies.margin.study import attribution, distance, margin_scale, margin_table

    rc = builder()
    n = 64
    d = distance(rc, n)
    success = d["tension"] <= 0.5  # success exactly when the tension lies within half its range
    rows = [{"engine": "e", "scale": s, "member": j, "category": "x", "success": bool(ok if s == 1.0 else s < 1)}
            for s in (0.5, 1.0, 2.0) for j, ok in enumerate(success)]
    members = pd.DataFrame(rows)
    table = margin_table(members)
    assert table["successes"].tolist() == [n, int(success.sum()), 0]
    scales = margin_scale(table, 0.8)
    assert scales.iloc[0].to_dict() == {"engine": "e", "holds_up_to": 0.5, "falls_at": 1.0}
    factors = attribution(members, rc).set_index("factor")
    assert factors.loc["tension", "p_within_half"] == 1.0
    assert factors.loc["tension", "gain_if_halved"] == pytest.approx(1 - success.mean())
    assert factors.loc["tension", "eta2"] == pytest.approx(1.0)  # the quartile bins split exactly at d = 1/2
    assert factors["eta2"].drop("tension").max() < 0.5
    assert {"masses[0]", "masses[3]", "crouch[2]", "pulleys[1]"} <= set(factors.index)


def test_the_margin_figure_draws_a_scale_where_every_run_landed():
    """All successes give p = 1 and an upper bound that can miss it by a rounding error: no bar, no crash."""
    import pandas as pd

    from pipeline.studies.margin.figures import margin_figure
    from pipeline.studies.margin.study import margin_table

    members = pd.DataFrame([{"engine": "e", "scale": s, "member": j, "category": "x", "success": s < 1 or j % 2 == 0}
                            for s in (0.5, 1.0) for j in range(64)])
    table = margin_table(members)
    table.loc[table["successes"] == table["runs"], "p_high"] = 1.0 - 1e-16
    bars = margin_figure(table, 0.8, "t").axes[0].containers[0]  # one engine: one errorbar container
    segments = bars.lines[2][0].get_segments()  # per scale, the bar from (x, low) to (x, high)
    p = sorted(table["p_success"], reverse=True)  # scales 0.5 and 1 in order: p 1, then 0.5
    assert [(seg[0][1] <= pi <= seg[1][1]) for seg, pi in zip(segments, p, strict=True)] == [True, True]
    assert segments[0][1][1] == 1.0  # the all-success scale: no bar above p


def test_cached_ensembles_of_the_existing_groups_keep_their_keys():
    from pipeline.ensembles.ensemble import simulation_part

    assert not {"mass_rel", "crouch_tol"} & set(simulation_part(RobustConfig()))
    assert {"mass_rel", "crouch_tol"} <= set(simulation_part(builder()))


@pytest.mark.parametrize("engine", ["mujoco", "pybullet", "ode"])
def test_the_cylinder_robot_clears_the_threshold_on_a_30_mm_stroke(engine):
    """conf/optimized/builder_stroke30.yaml is searched with the paper's cylinder's stroke: its wire travels
    beyond 30 mm to lift-off, the cylinder's work is T x 30 mm, and the nominal jump still lands above 200 mm."""
    spec = jump_spec(f"sim={engine}", "+optimized=builder_stroke30")
    outcome, _ = simulate(spec)
    assert outcome.category == SUCCESS and outcome.height > 200.0
    assert outcome.wire_travel > 30.0 and outcome.wire_work == pytest.approx(spec.tension * 0.030)
