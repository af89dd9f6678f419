"""The unknowns, the sensitivity screening and the calibration."""

from __future__ import annotations

import functools
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import ConfigError, FrameConfig, StudyConfig, TendonModel, validate
from pipeline.model import paper
from pipeline.model.design import PARAMETERS, make_grid
from pipeline.model.robot import build_robot

ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def study_config(*overrides: str) -> StudyConfig:
    """Composed once per set of overrides (never mutated by the tests: `apply` copies)."""
    return OmegaConf.to_object(compose_config("calibrate", list(overrides)))


def test_every_unknown_has_a_range_and_a_reason_and_applies() -> None:
    from pipeline.unknowns import apply, from_unit

    cfg = study_config()
    assert len(cfg.unknowns) >= 13
    for name, u in cfg.unknowns.items():
        assert u.reason, name
        assert (u.choices is not None) != (u.low is not None and u.high is not None), name
    active = {n: u for n, u in cfg.unknowns.items() if u.engine is None or u.engine == cfg.sim.engine}
    for x in (0.0, 1.0):  # every unknown at either end of its range at once: a valid config and crouch
        new = apply(cfg, {name: from_unit(u, x) for name, u in active.items()})
        assert build_robot(new.robot).crouch_problem() is None, x
    new = apply(cfg, {"knee_stop": 5.0, "tendon": "eq1", "frame_dy": 12.5})
    assert new.robot.stop_upper_deg == [120.0, 5.0, 140.0]
    assert new.tendon.model == TendonModel.eq1 and new.frame.dy_mm == 12.5
    assert cfg.robot.stop_upper_deg == [120.0, 0.0, 140.0]  # the original is untouched
    with pytest.raises(ConfigError):
        apply(cfg, {"friction": -1.0})


def test_defaults_are_unchanged_by_the_unknowns() -> None:
    """The study configs compose the sweep's defaults: nothing the pipeline computes moves."""
    from pipeline.studies.calibrate.search import default_setting
    from pipeline.unknowns import apply

    cfg = study_config("sim=pybullet")
    base = OmegaConf.to_object(compose_config("pipeline", []))
    for part in ("robot", "actuator", "tendon", "sim", "outcome", "grid"):
        if part != "grid":
            assert getattr(cfg, part) == getattr(base, part), part
    assert cfg.frame == FrameConfig()
    assert apply(cfg, default_setting(cfg)).robot == base.robot


def test_frame_maps_designs_and_equals_a_shifted_box() -> None:
    from pipeline.unknowns import grid_equivalent, to_ours

    cfg = study_config("grid=smoke")
    designs = make_grid(cfg.grid)
    assert to_ours(FrameConfig(), designs).equals(designs)
    for frame in (FrameConfig(3.0, -7.5, False), FrameConfig(-2.0, 20.0, True)):
        ours = to_ours(frame, designs)
        box = grid_equivalent(frame, cfg.grid)
        shifted = make_grid(type(cfg.grid)(**{**{p: box[p] for p in PARAMETERS}, "step": cfg.grid.step}))
        a = ours[list(PARAMETERS)].sort_values(list(PARAMETERS)).to_numpy()
        b = shifted[list(PARAMETERS)].sort_values(list(PARAMETERS)).to_numpy()
        np.testing.assert_allclose(a, b, atol=1e-9)


def _fake_sweep(n_designs: int, means: dict, sizes: dict, sds: dict) -> SimpleNamespace:
    rows = [{"cluster": k, "size": sizes[k], **{f"{p}_mean": means[k][i] for i, p in enumerate(PARAMETERS)},
             **{f"{p}_sd": sds[k][i] for i, p in enumerate(PARAMETERS)}} for k in sorted(means)]
    n = sum(sizes.values())
    return SimpleNamespace(outcomes=pd.DataFrame(index=range(n_designs)), solutions=pd.DataFrame(index=range(n)),
                           table=pd.DataFrame(rows))


def test_objective_is_zero_for_the_paper_and_matches_one_to_one() -> None:
    from pipeline.unknowns import Terms, objective

    cfg = study_config()
    exact = _fake_sweep(194481, paper.CLUSTER_MEANS, {**paper.CLUSTER_SIZES, 5: 1}, paper.CLUSTER_SDS)
    exact.table = exact.table[exact.table["cluster"] <= 4]
    terms = objective(exact, cfg)
    assert terms.count_term == pytest.approx(0.0) and terms.means_term == 0.0
    assert terms.sizes_term == pytest.approx(0.0)
    assert terms.matched() == 4 and all(terms.matches[k].within_1p5sd for k in range(1, 5))
    assert Terms.from_attrs(terms.attrs()) == terms  # as a trial stores them, and back
    # our clusters in another order: matched one to one all the same
    order = {1: 3, 2: 4, 3: 1, 4: 2}
    shuffled = _fake_sweep(194481, {order[k]: m for k, m in paper.CLUSTER_MEANS.items()},
                           {1: 300, 2: 200, 3: 100, 4: 58}, paper.CLUSTER_SDS)
    terms = objective(shuffled, cfg)
    assert terms.means_term == 0.0 and [terms.matches[k].cluster for k in range(1, 5)] == [3, 4, 1, 2]
    empty = objective(_fake_sweep(2401, {}, {}, {}), cfg)
    assert empty.means_term == cfg.calibrate.max_distance and empty.matches[1].cluster == -1
    assert empty.sizes_term == pytest.approx(sum(paper.CLUSTER_SIZES.values()) / paper.SOLUTIONS)


def test_elementary_effects_equal_salib() -> None:
    from SALib.analyze import morris

    from pipeline.studies.sensitivity.study import elementary_effects, problem, samples

    cfg = study_config()
    x = samples(cfg)
    k = problem(cfg)["num_vars"]
    assert len(x) == cfg.sensitivity.trajectories * (k + 1)
    y = 3 * x[:, 0] - 2 * x[:, 1] ** 2 + x[:, 2] * x[:, 3]
    ours = elementary_effects(x, y, k)
    ref = morris.analyze(problem(cfg), x, y, num_levels=cfg.sensitivity.levels)
    np.testing.assert_allclose([np.abs(e).mean() for e in ours], ref["mu_star"], rtol=1e-12)
    assert np.allclose(ours[0], 3.0)


def _calibrate(tmp: Path, cache: Path, *extra: str, **popen) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "pipeline.calibrate", "grid=smoke", "calibrate.rerun=false",
           "calibrate.sweep_chunk=9", f"hydra.run.dir={tmp / 'run'}", f"cache_dir={cache}", "executor.n_jobs=1",
           *extra]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen)


def _complete(db: Path) -> int:
    with sqlite3.connect(db) as con:
        return con.execute("select count(*) from trials where state = 'COMPLETE'").fetchone()[0]


@pytest.mark.slow
def test_calibrate_stores_trials_resumes_after_kill_and_best_reproduces(tmp_path: Path) -> None:
    """`make calibrate` on the smoke grid: trials in SQLite, kill -9 mid-trial, resume, and the best
    setting written as a config file gives the stored objective exactly (on an empty cache)."""
    cache = tmp_path / "cache"
    proc = _calibrate(tmp_path, cache, "calibrate.trials=4", start_new_session=True)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if "[calibrate] trial 1 (2/4)" in line:
            time.sleep(1.0)
            os.killpg(proc.pid, signal.SIGKILL)  # in the middle of trial 2
            break
    proc.wait()
    db = tmp_path / "run" / "calibration.db"
    assert 2 <= _complete(db) < 4, "".join(lines)
    resumed = _calibrate(tmp_path, cache, "calibrate.trials=4")
    text = resumed.communicate()[0]
    assert resumed.returncode == 0, text
    assert "was interrupted: marked failed, its setting queued again" in text
    with sqlite3.connect(db) as con:
        assert con.execute("select count(*) from trials where state = 'FAIL'").fetchone()[0] == 1
    assert _complete(db) == 4
    summary = json.loads((tmp_path / "run" / "calibration.json").read_text())
    assert summary["trials"] == 4
    report = (tmp_path / "run" / "calibration.md").read_text().splitlines()
    assert report[2].startswith("**Verdict: does a setting reproduce Table 2 on this grid? ")
    assert "Files: `best.yaml`, `best_pipeline.yaml`." in "\n".join(report)  # cited from the declarations
    assert "![optuna_history](optuna_history.png)" in report
    best_yaml = tmp_path / "run" / "best.yaml"
    assert best_yaml.read_text().startswith("# @package _global_")
    check = _calibrate(tmp_path / "eval", tmp_path / "fresh_cache", "calibrate.evaluate=true",
                       f"calibrate.setting_file={best_yaml}")
    out = check.communicate()[0]
    assert check.returncode == 0, out
    terms = json.loads((tmp_path / "eval" / "run" / "evaluate.json").read_text())
    assert terms["objective"] == summary["best_value"]


@pytest.mark.slow
def test_sensitivity_writes_ranked_effects(tmp_path: Path) -> None:
    """`python -m pipeline.sensitivity` on the smoke grid, one trajectory: report, table and plot."""
    run = subprocess.run([sys.executable, "-m", "pipeline.sensitivity", "grid=smoke", "sensitivity.trajectories=1",
                          f"hydra.run.dir={tmp_path}", f"cache_dir={tmp_path / 'cache'}"],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    table = pd.read_csv(tmp_path / "sensitivity.csv")
    assert set(table["output"]) == {"successes", "centroid_x_h", "centroid_y_h", "centroid_x_k", "centroid_y_k",
                                    "mean_height", "fall_share"}
    assert (tmp_path / "effects.png").stat().st_size > 0
    assert "## Ranking" in (tmp_path / "sensitivity.md").read_text()
    assert (tmp_path / "sensitivity.md").read_text().splitlines()[2].startswith("**Verdict: ")
    text = (tmp_path / "sensitivity.md").read_text()  # every declared file is written and cited by its name
    assert "![effects](effects.png)" in text and "`sensitivity_runs.csv`, `sensitivity.json`" in text
    sweeps = pd.read_csv(tmp_path / "sensitivity_runs.csv")
    assert json.loads((tmp_path / "sensitivity.json").read_text())["sweeps"] == len(sweeps)


def test_the_screening_opens_with_its_verdict() -> None:
    """The three unknowns of lowest mean rank, those without any effect, and a word when no sweep succeeded."""
    from pipeline.studies.sensitivity.report import verdict
    from pipeline.unknowns import METRICS

    rank = pd.DataFrame({"unknown": ["frame_dy", "dt", "flip", "friction", "fall_links"],
                         **{m: [9.0, 5.0, 3.0, 1.0, 0.0] for m in METRICS}, "mean_rank": [1.0, 2.0, 3.0, 4.0, 5.0]})
    text = verdict(rank, pd.DataFrame({"successes": [0, 0]}))
    assert text.startswith("**Verdict: frame_dy (1.0), dt (2.0), flip (3.0) decide the result most**")
    assert "No effect at all on any output: fall_links." in text and "No sweep has a success" in text
    assert "No sweep has a success" not in verdict(rank, pd.DataFrame({"successes": [0, 3]}))


def test_region_counts_successes_on_the_box_bounds() -> None:
    from pipeline.config import GridConfig
    from pipeline.unknowns import region

    grid = GridConfig(x_h=[0, 30], y_h=[-125, -95], x_k=[-15, 15], y_k=[-238.75, -208.75], step=15)
    s = pd.DataFrame({"x_h": [0.0, 30.0], "y_h": [-95.0, -95.0], "x_k": [0.0, 15.0], "y_k": [-223.75, -223.75]})
    r = region(s, grid).set_index("coordinate")
    assert r.loc["y_h", "on upper bound"] == 2 and r.loc["x_h", "on lower bound"] == 1
    assert r.loc["y_h", "centroid"] == -95.0 and r.loc["y_k", "on upper bound"] == 0


def test_calibration_searches_the_named_unknowns_only() -> None:
    from pipeline.studies.calibrate.search import default_setting, searched

    cfg = study_config("calibrate.search=[friction,tendon]")
    assert list(searched(cfg)) == ["friction", "tendon"]
    assert default_setting(cfg) == {"friction": 0.8, "tendon": "wire"}
    with pytest.raises(ConfigError, match="no_such_unknown not in the unknowns"):
        validate(study_config("calibrate.search=[friction,no_such_unknown]"))
    with pytest.raises(ConfigError, match="ode_erp: sim.engine=mujoco does not read"):  # searched in ode only
        validate(study_config("calibrate.search=[friction,ode_erp]"))


def test_a_list_choice_goes_through_optuna_as_its_label(tmp_path: Path) -> None:
    """outcome.fall_links' choices are lists, which Optuna cannot store: the study sees 'a+b' labels,
    `apply` and the written best.yaml the lists; an unknown label is refused."""
    from pipeline.studies.calibrate.search import default_setting
    from pipeline.unknowns import apply, choice_label, setting_yaml

    cfg = study_config("calibrate.search=[fall_links,foot_side]")
    u = cfg.unknowns["fall_links"]
    assert [choice_label(c) for c in u.choices] == ["trunk+actuator+thigh+shank", "trunk+actuator+thigh",
                                                     "trunk+actuator"]
    assert default_setting(cfg) == {"fall_links": "trunk+actuator+thigh+shank", "foot_side": -1.0}
    assert apply(cfg, {"fall_links": "trunk+actuator"}).outcome.fall_links == ["trunk", "actuator"]
    assert apply(cfg, {"fall_links": ["trunk", "actuator"]}).outcome.fall_links == ["trunk", "actuator"]
    path = tmp_path / "best.yaml"
    path.write_text(setting_yaml(cfg, {"fall_links": "trunk+actuator", "foot_side": -0.75}))
    stored = OmegaConf.load(path)
    assert list(stored.outcome.fall_links) == ["trunk", "actuator"] and stored.robot.foot_side == -0.75
    with pytest.raises(ConfigError):
        apply(cfg, {"fall_links": "trunk+shank"})


def test_a_new_study_tries_the_start_setting_second(tmp_path: Path) -> None:
    """calibrate.start_from: the default first, then the stored best (its searched keys; the rest at their
    defaults), so a study over more unknowns starts where an earlier one ended."""
    from pipeline.cli import merge_setting
    from pipeline.studies.calibrate.search import open_study

    cfg = study_config("calibrate.search=[frame_dy,foot_side,fall_links]",
                       f"calibrate.start_from={ROOT / 'conf' / 'calibrated' / 'best.yaml'}")
    study = open_study(cfg, tmp_path, merge_setting(cfg, cfg.calibrate.start_from, "calibrate.start_from"),
                       log=lambda _: None)
    first, second = (t.system_attrs["fixed_params"] for t in study.get_trials(deepcopy=False))  # queued
    assert first == {"frame_dy": 0.0, "foot_side": -1.0, "fall_links": "trunk+actuator+thigh+shank"}
    assert second["frame_dy"] == pytest.approx(12.737357954745939) and second["foot_side"] == -1.0


def test_the_plan_says_what_the_re_runs_cost_before_the_study_starts() -> None:
    """A small study's re-runs stay small by default (half its grid's step: 5^4 designs for the smoke grid's
    3^4); the paper grid's only when asked, announced with their size; a coarse rerun_step keeps them smaller
    still (the sweeps: the finer grid in the study's engine, both grids in the second)."""
    from pipeline.studies.calibrate.search import plan, rerun_sweeps

    small = study_config("grid=smoke", "calibrate.trials=3")
    assert [(e, g.step) for e, g in rerun_sweeps(small, "pybullet")] == [("mujoco", 7.5), ("pybullet", 15.0),
                                                                          ("pybullet", 7.5)]
    text = plan(small, "pybullet")
    assert text.startswith("3 trials of 81 designs in mujoco (about ")
    assert "then the best 3 re-run on the 7.5 mm grid, half the search grid's 15 mm, and in the second engine: " \
           "1,875 designs in mujoco + 2,118 designs in pybullet (about " in text
    paper = plan(study_config("grid=smoke", "calibrate.trials=3", "calibrate.rerun_step=1.5"), "pybullet")
    assert "re-run on the 1.5 mm grid and in the second engine: 583,443 designs in mujoco + " \
           "583,686 designs in pybullet (about " in paper
    coarse = study_config("grid=smoke", "calibrate.rerun_step=15")
    assert [(e, g.step) for e, g in rerun_sweeps(coarse, "pybullet")] == [("pybullet", 15.0)]
    assert "243 designs in pybullet" in plan(coarse, "pybullet")
    assert rerun_sweeps(coarse, None) == [] and "nothing new" in plan(coarse, None)
    alone = plan(study_config("grid=smoke", "calibrate.rerun=false"), "pybullet")
    assert alone.startswith("20 trials of 81 designs in mujoco (about ") and "re-run" not in alone
