"""The robust stage: intervals, perturbations, determinism, screening == full ensemble."""

from __future__ import annotations

import io
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from scipy.stats import binomtest

from pipeline.cli import compose_config
from pipeline.config import DesignConfig, PipelineConfig, RobustConfig
from pipeline.ensembles import ensemble as ens
from pipeline.ensembles.factors import draws, dt_level, member
from pipeline.ensembles.ranking import robust_set
from pipeline.model.design import PARAMETERS, design_of, make_grid
from pipeline.model.paper import CLUSTER_MEANS, CLUSTER_SDS
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep.robust.select import distances_to_paper
from tests.conftest import jump_config, jump_spec, study


def pipeline_config(*overrides: str) -> PipelineConfig:
    return OmegaConf.to_object(compose_config("pipeline", list(overrides)))


def test_config_group_and_off():
    assert pipeline_config().robust.enabled
    off = pipeline_config("robust=off")
    assert not off.robust.enabled and off.robust.p_min == RobustConfig().p_min


@pytest.mark.parametrize("k,n", [(0, 16), (16, 16), (5, 16), (1, 64), (63, 64), (0, 1), (1, 1)])
def test_wilson_matches_scipy(k, n):
    low, high = ens.wilson(k, n)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert low == pytest.approx(ci.low, abs=1e-12) and high == pytest.approx(ci.high, abs=1e-12)


@pytest.mark.parametrize("confidence", [0.5, 0.8, 0.9, 0.99, 0.999])
@pytest.mark.parametrize("k,n", [(0, 16), (5, 16), (16, 16), (31, 32), (1, 1)])
def test_wilson_matches_scipy_at_other_confidence_levels(k, n, confidence):
    low, high = ens.wilson(k, n, confidence)
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    assert low == pytest.approx(ci.low, abs=1e-12) and high == pytest.approx(ci.high, abs=1e-12)


def test_forced_success_and_failure_give_p_one_and_zero():
    """A design forced to succeed (or fail) every run: p 1 (0) with the Wilson bounds of n/n (0/n)."""
    rc = RobustConfig(sequential=False, max_runs=16)
    n = rc.max_runs
    ok = ens.summarise([SUCCESS] * n, np.full(n, 250.0), np.full(n, 10.0), rc)
    bad = ens.summarise(["too_low"] * n, np.full(n, 150.0), np.full(n, np.nan), rc)
    z2 = 1.959963984540054**2
    assert ok["p_success"] == 1.0 and ok["p_high"] == 1.0 and ok["p_low"] == pytest.approx(n / (n + z2))
    assert bad["p_success"] == 0.0 and bad["p_low"] == 0.0 and bad["p_high"] == pytest.approx(z2 / (n + z2))
    assert bad["n_too_low"] == n and np.isnan(bad["margin_median"])


def test_forced_outcomes_through_the_simulator():
    """Through real runs: a zero tension never lifts off (p 0); the interval is the Wilson one of 0/n."""
    cfg = jump_config("sim=mujoco", "actuator.tension=0")
    rc = RobustConfig(sequential=False, max_runs=8, tension_rel=0.0)
    row = ens.ensemble(Jumper(run_spec(cfg)), [DesignConfig(*CLUSTER_MEANS[1])], rc)[0]
    assert row["runs"] == 8 and row["successes"] == 0 and row["p_low"] == 0.0
    assert row["p_high"] == pytest.approx(binomtest(0, 8).proportion_ci(method="wilson").high)


def test_perturbations_stay_in_their_ranges():
    rc = RobustConfig(dt_factors=[1])
    u = draws(rc, 64)
    assert {name: cols.shape for name, cols in u.items()} == {
        "pulleys": (64, 4), "tension": (64, 1), "friction": (64, 1), "wire_ends": (64, 4), "timestep": (64, 0)}
    assert all((cols >= 0).all() and (cols < 1).all() for cols in u.values())
    base = jump_spec("sim=mujoco")
    design = DesignConfig(*CLUSTER_MEANS[2])
    for j in range(64):
        s = member(base.with_design(design), u, j, rc)
        assert abs(s.p1a[0] * 1e3 - design.x_h) <= rc.pulley_tol + 1e-9
        assert abs(s.p2a[1] * 1e3 - design.y_k) <= rc.pulley_tol + 1e-9
        assert abs(s.tension / base.tension - 1) <= rc.tension_rel + 1e-12
        assert rc.friction[0] <= s.physics.friction <= rc.friction[1]
        assert abs(s.p0a[0] - base.robot.p0a[0]) * 1e3 <= rc.wire_end_tol + 1e-9
        assert s.physics.engine_key() == base.physics.engine_key()  # one engine for all members


@pytest.mark.parametrize(("levels", "refused"), [([2], True), ([4], True), ([1], False), ([2, 4], False)])
def test_one_timestep_level_other_than_sim_dt_is_refused_before_any_work(levels, refused, tmp_path):
    """One level is no factor (no member draws it): [2] ran every member at sim.dt while the report said
    "the timestep fixed at sim.dt / 2". It is refused, naming the key; [1] and two levels or more are kept."""
    from pipeline.cli import UsageError, check

    typed = f"[{','.join(map(str, levels))}]"
    overrides = [f"robust.dt_factors={typed}", f"cache_dir={tmp_path / 'c'}"]
    if not refused:
        assert check("pipeline", overrides, writes_run_dir=False).robust.dt_factors == levels
        return
    with pytest.raises(UsageError) as err:
        check("pipeline", overrides, writes_run_dir=False)
    assert str(err.value) == (f"robust.dt_factors={typed}: one timestep level must be [1]: for another fixed step "
                              "set sim.dt")


def test_dt_levels_balanced_and_their_physics_that_of_the_config_at_that_dt():
    rc = RobustConfig(dt_factors=[1, 2])
    u = draws(rc, 256)
    levels = np.array([dt_level(row, rc) for row in u["timestep"]])
    for n in (2, 4, 8, 12, 64, 256):  # every prefix a design can hold (runs come in rounds of 4)
        assert (levels[:n] == 0).sum() == n // 2
    cfg = jump_config("sim=mujoco")
    base = run_spec(cfg)
    half = run_spec(jump_config("sim=mujoco", f"sim.dt={cfg.sim.dt / 2}")).physics
    design = DesignConfig(*CLUSTER_MEANS[2])
    for j, level in enumerate(levels[:8]):
        s = member(base.with_design(design), u, j, rc)
        assert s.physics.engine_key() == (base.physics if level == 0 else half).engine_key()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco", "ode"])
def test_runs_of_two_timesteps_in_one_call(engine):
    """Runs at dt and dt/2 mixed in one `run_specs` call: each result, in order, is the one of its spec run
    alone, and a run at dt/2 is the run of the configuration at dt/2 (the timestep really changes)."""
    cfg = jump_config(f"sim={engine}")
    rc = RobustConfig(dt_factors=[1, 2])
    jumper = Jumper(run_spec(cfg))
    designs = [DesignConfig(*CLUSTER_MEANS[4]), DesignConfig(*CLUSTER_MEANS[1])]
    u = draws(rc, 4)
    specs = [member(jumper.spec.with_design(d), u, j, rc) for d in designs for j in range(4)]
    assert len({s.dt for s in specs}) == 2
    together = jumper.run_specs(specs)
    alone = [Jumper(run_spec(cfg)).run_specs([s])[0] for s in specs]
    assert [o.as_row() for o, _ in together] == [o.as_row() for o, _ in alone]
    nominal = jumper.spec.with_design(designs[0]).with_dt(cfg.sim.dt / 2)
    at_half = Jumper(jump_spec(f"sim={engine}", f"sim.dt={cfg.sim.dt / 2}")).run(designs[0])[0]
    assert jumper.run_specs([nominal])[0][0].as_row() == at_half.as_row()


def test_levels_columns_add_up(smoke):
    cfg, spec, outcomes = smoke
    designs = outcomes.loc[outcomes["design_id"].isin([74, 11]), ["design_id", *PARAMETERS]].reset_index(drop=True)
    table = ens.robust_chunk(replace(cfg.robust, dt_factors=[1, 2], max_runs=16, sequential=False), spec, designs)
    assert list(table.columns[-4:]) == ["runs_dt1", "successes_dt1", "runs_dt2", "successes_dt2"]
    assert (table["runs_dt1"] == 8).all() and (table["runs_dt1"] + table["runs_dt2"] == table["runs"]).all()
    assert (table["successes_dt1"] + table["successes_dt2"] == table["successes"]).all()


@pytest.fixture(scope="module")
def smoke():
    cfg = pipeline_config("sim=mujoco", "grid=smoke")
    spec = run_spec(cfg).sweep_key()
    designs = make_grid(cfg.grid)
    nominal = pd.DataFrame([o.as_row() for o, _ in Jumper(spec).run_many(
        [design_of(r) for _, r in designs.iterrows()])])
    return cfg, spec, pd.concat([designs, nominal], axis=1)


def test_same_seed_byte_identical_other_seed_differs(smoke):
    cfg, spec, outcomes = smoke
    designs = outcomes.loc[ens.entering(outcomes, cfg.outcome.height_threshold, cfg.robust),
                           ["design_id", *PARAMETERS]].head(6).reset_index(drop=True)
    rc = replace(cfg.robust, max_runs=16)

    def parquet(seed: int, chunks: int) -> bytes:
        parts = [ens.robust_chunk(replace(rc, seed=seed), spec, p)
                 for p in (designs.iloc[i::chunks].sort_values("design_id") for i in range(chunks))]
        buf = io.BytesIO()
        pd.concat(parts, ignore_index=True).sort_values("design_id").reset_index(drop=True).to_parquet(
            buf, index=False)
        return buf.getvalue()

    a = parquet(0, 1)
    assert a == parquet(0, 3)  # the same seed, chunked differently: the same bytes
    assert a != parquet(1, 1)


def test_screened_equals_full(smoke):
    """On the smoke grid with the full ensemble for every design (no screening, no sequential stopping):
    every screened-out design has no success in any run, and the robust set (and every design's decision
    above / below p_min) equals the screened, sequential one."""
    cfg, spec, outcomes = smoke
    rc = replace(cfg.robust, max_runs=32, first_runs=16, round_runs=16)
    all_designs = outcomes[["design_id", *PARAMETERS]]
    full = ens.robust_chunk(replace(rc, screen=False, sequential=False), spec, all_designs)
    enter = ens.entering(outcomes, cfg.outcome.height_threshold, rc)
    fast = ens.robust_chunk(rc, spec, all_designs[enter].reset_index(drop=True))
    skipped = full[~full["design_id"].isin(fast["design_id"])]
    assert (skipped["successes"] == 0).all()
    assert set(robust_set(full, rc.p_min)["design_id"]) == set(robust_set(fast, rc.p_min)["design_id"])
    assert int(fast["runs"].sum()) < int(full["runs"].sum())


NEAR_BEST = [(0, 0, 0, 0), (0, 0, -1, 0), (-1, 0, 0, 0), (-1, 1, -1, 0), (-1, -1, -1, -1), (1, 1, -1, 1),
             (1, 1, 0, 1), (0, 1, 1, 1), (1, 1, 1, 1), (-1, 1, 1, 1)]  # 4 mm steps in (x_h, y_h, x_k, y_k)


def _decision(row: pd.Series, p_min: float) -> str:
    return "robust" if row["p_low"] > p_min else "not robust" if row["p_high"] < p_min else "undecided"


def test_screened_decides_every_design_as_the_full_ensemble_does_where_designs_are_robust():
    """Around conf/optimized/best.yaml's design (MuJoCo), where designs are robust, with nominal successes
    jumping 214-275 mm (beyond the screening band, which the paper's robot set): each design's decision
    (robust, not robust, undecided) with 32 runs each equals the screened, sequential one's, and every design
    the screening skips is one the full ensemble finds not robust."""
    cfg = pipeline_config("sim=mujoco", "+optimized=best")
    spec, d, step = run_spec(cfg).sweep_key(), cfg.design, 4.0
    designs = pd.DataFrame([{"design_id": i, "x_h": d.x_h + a * step, "y_h": d.y_h + b * step,
                             "x_k": d.x_k + c * step, "y_k": d.y_k + e * step}
                            for i, (a, b, c, e) in enumerate(NEAR_BEST)])
    nominal = pd.DataFrame([o.as_row() for o, _ in Jumper(spec).run_many(
        [design_of(r) for _, r in designs.iterrows()])])
    rc = replace(cfg.robust, max_runs=32, first_runs=16, round_runs=16)
    full = ens.robust_chunk(replace(rc, screen=False, sequential=False), spec, designs).set_index("design_id")
    enter = ens.entering(pd.concat([designs, nominal], axis=1), cfg.outcome.height_threshold, rc)
    fast = ens.robust_chunk(rc, spec, designs[enter].reset_index(drop=True)).set_index("design_id")
    decided = {i: _decision(row, rc.p_min) for i, row in full.iterrows()}
    assert set(decided.values()) == {"robust", "not robust", "undecided"}  # the comparison compares something
    assert {i: _decision(row, rc.p_min) for i, row in fast.iterrows()} == {i: decided[i] for i in fast.index}
    skipped = set(full.index) - set(fast.index)
    assert skipped and all(decided[i] == "not robust" for i in skipped)
    assert (nominal.loc[list(skipped), "category"] != SUCCESS).all()  # a nominal success always enters
    assert (nominal.loc[nominal["category"] == SUCCESS, "height"] > cfg.outcome.height_threshold
            + rc.screen_above).any()


def test_tolerance_radius_rule():
    curve = pd.DataFrame({"rho": [0.25, 0.5, 1.0, 2.0], "p_low": [0.9, 0.85, 0.7, 0.9],
                          "p_success": [1.0, 0.95, 0.85, 0.95]})
    assert ens.tolerance_radius(curve, 0.8) == (0.5, 2.0)
    assert all(np.isnan(ens.tolerance_radius(curve.assign(p_low=0.1, p_success=0.1), 0.8)))


def test_distances_to_the_paper_means_in_paper_sds():
    """A design at paper mean 1 is 0 SD from it; one SD off in x_h and two in y_k is sqrt(5) from it;
    without a robust cluster the cluster columns are empty, the best-design columns are not."""
    sd = np.array(CLUSTER_SDS[1])
    at, off = np.array(CLUSTER_MEANS[1]), np.array(CLUSTER_MEANS[1]) + sd * [1, 0, 0, 2]
    table = pd.DataFrame({"design_id": [7, 8, 9], **{p: [at[i], off[i], 0.0] for i, p in enumerate(PARAMETERS)},
                          "successes": [3, 5, 0], "p_success": [0.3, 0.5, 0.0], "p_low": [0.1, 0.2, 0.0],
                          "p_high": [0.6, 0.8, 0.1], "runs": [10, 10, 10]})
    none = distances_to_paper(pd.DataFrame(), table, 10, CLUSTER_MEANS).set_index("paper_cluster")
    assert none.loc[1, "nearest_best_design"] == 7 and none.loc[1, "distance_sd_best"] == 0.0
    assert none["nearest_robust_cluster"].isna().all() and none["distance_sd"].isna().all()
    only_off = distances_to_paper(pd.DataFrame(), table, 1, CLUSTER_MEANS).set_index("paper_cluster")  # best p_low: 8
    assert only_off.loc[1, "nearest_best_design"] == 8
    assert only_off.loc[1, "distance_sd_best"] == pytest.approx(np.sqrt(5))
    stats = pd.DataFrame({"cluster": [4], **{f"{p}_mean": [off[i]] for i, p in enumerate(PARAMETERS)}})
    robust = distances_to_paper(stats, table, 10, CLUSTER_MEANS).set_index("paper_cluster")
    assert robust.loc[1, "nearest_robust_cluster"] == 4 and robust.loc[1, "distance_sd"] == pytest.approx(np.sqrt(5))


# The pre-change fixtures: `python -m pipeline grid=smoke sim=mujoco robust.max_runs=16 robust.refine=2
# robust.refine_runs=32 robust.tolerance_runs=8 robust.recordings=0 replay.enabled=false stability.factors=[]`
# (+ robust.sequential=false for the _full one), run by the commit before dt became a factor (fca7c37);
# their robust.parquet is copied to tests/fixtures.
FIXED_DT = ["grid=smoke", "sim=mujoco", "robust=fixed_dt", "robust.max_runs=16", "robust.refine=2",
            "robust.refine_runs=32", "robust.tolerance_runs=8", "robust.recordings=0", "replay.enabled=false",
            "stability.factors=[]"]


@pytest.mark.parametrize("fixture,extra", [
    ("robust_smoke_mujoco.parquet", []),
    pytest.param("robust_smoke_mujoco_full.parquet", ["robust.sequential=false"], marks=pytest.mark.slow),  # 2 studies
])
def test_one_dt_level_reproduces_the_fixed_dt_study(tmp_path, fixture, extra):
    """robust=fixed_dt (dt_factors [1] and the earlier sampling settings): robust.parquet holds exactly the rows
    the code before dt became a factor wrote."""
    cfg = pipeline_config(*FIXED_DT, *extra, f"cache_dir={tmp_path / 'cache'}")
    study(cfg, tmp_path / "run", log=lambda _: None)
    ours = pd.read_parquet(tmp_path / "run" / "robust.parquet")
    again: list[str] = []  # the robust stages are cached by the runner: a second run reuses every chunk
    study(cfg, tmp_path / "again", log=again.append)
    assert any(line.startswith("[robust] computed 0 of 1 chunks, reused 1") for line in again)
    assert (tmp_path / "again" / "robust.parquet").read_bytes() == (tmp_path / "run" / "robust.parquet").read_bytes()
    before = pd.read_parquet(Path(__file__).parent / "fixtures" / fixture)
    pd.testing.assert_frame_equal(ours, before, check_exact=True)

    def serialised(table: pd.DataFrame) -> bytes:
        buf = io.BytesIO()
        table.to_parquet(buf, index=False)
        return buf.getvalue()
    assert serialised(ours) == serialised(before)


def test_robust_is_declared_stages_of_the_study_and_off_skips_them():
    from pipeline.studies.sweep.dag import stages

    on = {s.name: s for s in stages(pipeline_config())}
    assert on["robust"].chunked and on["robust refine"].chunked and "robust recordings" in on
    assert not [s.name for s in stages(pipeline_config("robust=off")) if s.name.startswith("robust")]


def test_later_refine_rounds_take_the_designs_that_rise_once_the_best_are_refined():
    """Winner's curse: design 1 led on 10 runs and falls back once refined; round 2 then refines design 2,
    which now leads, and a round after that has nothing left to refine among the best."""
    from pipeline.studies.sweep.robust import stages as study_robust

    cfg = pipeline_config("robust.refine=1", "robust.refine_rounds=3")
    assert [s.name for s in study_robust.stages(cfg) if s.name.startswith("robust refine")] == [
        "robust refine", "robust refine 2", "robust refine 3"]
    rc, spec = cfg.robust, run_spec(cfg).sweep_key()
    row = {p: 0.0 for p in PARAMETERS}
    table = pd.DataFrame([{"design_id": 1, **row, "runs": 10, "successes": 8, "p_success": 0.8, "p_low": 0.49},
                          {"design_id": 2, **row, "runs": 10, "successes": 6, "p_success": 0.6, "p_low": 0.31}])
    _, first, _ = study_robust._refine(spec, rc, 2, table)
    assert first["design_id"].tolist() == [1]
    refined_1 = table.iloc[[0]].assign(runs=rc.refine_runs, successes=26, p_success=0.2, p_low=0.14)
    _, second, _ = study_robust._refine(spec, rc, 2, table, refined_1)
    assert second["design_id"].tolist() == [2]
    refined_2 = table.iloc[[1]].assign(runs=rc.refine_runs, successes=64, p_success=0.5, p_low=0.41)
    _, third, _ = study_robust._refine(spec, rc, 2, table, refined_1, refined_2)
    assert third.empty


def test_the_stage_cost_counts_every_refine_round_and_nothing_else():
    from pipeline.studies.sweep.robust.select import stage_time

    timings = {"simulate": 9.0, "robust designs": 4.0, "robust": 2.0, "robust refine": 1.0, "robust refine 2": 0.5,
               "robust tolerance": 7.0}
    assert stage_time(timings) == 3.5


def test_crashed_designs_are_rows_without_runs_and_not_cached():
    rc = RobustConfig()
    job = ens.ensemble_job(jump_spec("sim=mujoco"), rc)
    designs = pd.DataFrame({"design_id": [3, 4], **{p: [0.0, 1.0] for p in PARAMETERS}})
    rows = job.crashed(designs)
    assert list(rows.columns) == ["design_id", *PARAMETERS, *job.columns] and (rows["runs"] == 0).all()
    assert job.crashes(rows) == 2 and rows["p_low"].eq(0).all() and rows["p_high"].eq(1).all()
