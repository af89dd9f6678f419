"""The search for a robot that lands (`python -m pipeline.optimize`): its space writes what it says (keys
from their joints, stops that stay the crouch, masses that scale), a bad range is one line before anything
runs, the same seed gives the same study, a killed study resumes, and the winner is a config file the other
entry points take."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import optuna
import pandas as pd
import pytest

from pipeline.cli import UsageError, check, merge_setting
from pipeline.config import OptimizeStudyConfig, register_schemas, search_values, with_search
from pipeline.ensembles.ensemble import wilson
from pipeline.studies.optimize import search as opt
from tests.conftest import ONE_ENGINE_STUDY

SMALL = ["optimize.rungs=[4,8]", "optimize.batch=4", "robust=quick", "executor.n_jobs=1", *ONE_ENGINE_STUDY]


def composed(*overrides: str) -> OptimizeStudyConfig:
    register_schemas()
    return check("optimize", list(overrides), writes_run_dir=False)


def test_a_point_of_the_space_is_written_where_its_rows_say():
    cfg = composed(*SMALL)
    point = {"y_h": 12.0, "crouch_hip": 101.0, "foot_length": 75.0, "p0a_x": -20.0, "tension": 15.0}
    moved = with_search(cfg, cfg.search, point)
    (_, hip), _, _ = cfg.robot.joints_mm()
    assert moved.design.y_h == hip + 12.0  # from the hip
    assert moved.robot.crouch_deg[0] == moved.robot.stop_upper_deg[0] == 101.0  # the stop stays the crouch
    assert moved.robot.foot.mass == pytest.approx(cfg.robot.foot.mass * 75.0 / 60.0)  # the mass follows the length
    assert moved.robot.actuator_center[0] == pytest.approx(cfg.robot.actuator_center[0] + (-20.0 + 11.5))
    assert moved.actuator.tension == 15.0 and cfg.actuator.tension == 10.0  # a copy: the start is untouched
    back = search_values(moved, cfg.search)
    assert all(back[k] == pytest.approx(v) for k, v in point.items())
    untouched = set(cfg.search) - set(point)
    assert all(back[k] == pytest.approx(v) for k, v in search_values(cfg, cfg.search).items() if k in untouched)


@pytest.mark.parametrize(("args", "named"), [
    (["search.foot_behind_ankle.high=70"], "search.foot_behind_ankle.high=70: gives robot.foot_behind_ankle=70"),
    (["search.x_h.high=80"], "search.x_h.high=80: gives design.x_h=80.0: puts P1a 80 mm across the thigh"),
    (["search.tension.key=actuator.tensio"], "search.tension.key=actuator.tensio: names no key"),
    (["search.tension.low=30"], "search.tension.low=30"),
    (["optimize.rungs=[16,50]"], "optimize.rungs=[16,50]: must grow by one integer factor"),
    (["robot.kp_flight=null"], "search.kp_flight.key=robot.kp_flight: holds None"),
    (["optimize.final_seed=0"], "optimize.final_seed=0: must differ from robust.seed=0"),
    (["robust.seed=1"], "optimize.final_seed=1: must differ from robust.seed=1"),
])
def test_a_range_that_cannot_work_is_one_line_naming_its_key(args, named):
    with pytest.raises(UsageError) as err:
        check("optimize", [*SMALL, *args], writes_run_dir=False)  # on Table 1's robot
    assert named in str(err.value) and "\n" not in str(err.value)


def test_the_same_seed_gives_the_same_study_and_every_rung_rule_holds(tmp_path):
    cfg = composed(*SMALL, "optimize.trials=12")
    studies = [opt.search(cfg, tmp_path / name, log=lambda _: None)[0] for name in ("a", "b")]
    tables = [opt.trial_table(s) for s in studies]
    assert tables[0].equals(tables[1]) and len(tables[0]) == 12
    assert tables[0].loc[0, "y_h"] == pytest.approx(30.0)  # the configured robot is trial 0
    complete = tables[0][(tables[0]["state"] == "complete") & tables[0]["runs"].notna()]
    pruned = tables[0][tables[0]["state"] == "pruned"]
    assert (complete["runs"] == 8).all() and (pruned["runs"] == 4).all() and len(pruned)
    for t in opt.finished(studies[0]):  # each trial's value: the Wilson lower bound of its own counts
        if opt.INVALID in t.user_attrs:
            continue
        low = wilson(t.user_attrs["successes"], t.user_attrs["runs"], cfg.robust.confidence)[0]
        assert t.value == t.intermediate_values[t.user_attrs["runs"]] == low  # a pruned one's: its last rung's
    start = studies[0].trials[0]  # its counts are those of its own ensemble, measured again
    again = opt.ensemble_of(cfg, opt.trial_config(cfg, start.params), start.user_attrs["runs"], cfg.robust.seed)
    assert again["successes"] == start.user_attrs["successes"] and again["p_low"] == start.value
    other = opt.trial_table(opt.search(replace(cfg, optimize=replace(cfg.optimize, seed=1, trials=4)),
                                       tmp_path / "c", log=lambda _: None)[0])  # its first batch
    assert not other[["x_h", "tension"]].equals(tables[0][["x_h", "tension"]].head(4))


def test_a_killed_study_resumes_where_it_stopped(tmp_path):
    cfg = composed(*SMALL, "optimize.trials=8")
    study, _ = opt.search(cfg, tmp_path, log=lambda _: None)
    first = opt.trial_table(study)
    study.ask()  # a trial a killed run left RUNNING
    more = replace(cfg, optimize=replace(cfg.optimize, trials=12))
    lines: list[str] = []
    resumed, before = opt.search(more, tmp_path, log=lines.append)
    assert before == 8
    states = [t.state for t in resumed.trials]
    assert states.count(optuna.trial.TrialState.FAIL) == 1 and len(opt.finished(resumed)) == 12
    assert opt.trial_table(resumed).head(8).equals(first)  # the trials already run are kept as they were
    assert any("marked FAIL" in line for line in lines) and any("resuming" in line for line in lines)


def test_a_ctrl_c_inside_a_storage_commit_stops_the_search_as_any_ctrl_c_does(tmp_path, monkeypatch):
    """Optuna's storage catches a Ctrl-C that lands in its commit and raises its own error from it: the search
    still stops as for a Ctrl-C elsewhere, saying what is stored (another storage error is not one)."""
    cfg = composed(*SMALL, "optimize.trials=8")

    def commit_interrupted(*_args, **_kwargs) -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as err:
            raise optuna.exceptions.StorageInternalError("An exception is raised during the commit.") from err

    monkeypatch.setattr(opt, "run_batch", commit_interrupted)
    with pytest.raises(KeyboardInterrupt, match=r"^0 finished trials are stored in .*optimize\.db$"):
        opt.search(cfg, tmp_path / "a", log=lambda _: None)

    def storage_broken(*_args, **_kwargs) -> None:
        raise optuna.exceptions.StorageInternalError("disk full")

    monkeypatch.setattr(opt, "run_batch", storage_broken)
    with pytest.raises(optuna.exceptions.StorageInternalError, match="disk full"):
        opt.search(cfg, tmp_path / "b", log=lambda _: None)


def test_the_winner_file_alone_gives_the_robot_and_the_study_s_numbers(tmp_path):
    """A search of another robot writes a best.yaml that, on top of the default config alone (Table 1's
    robot), is that robot with the winner's keys, and re-measured on the same members gives the study's own
    count (the shipped winner as a jump: tests/test_jump_record.py)."""
    from pipeline.optimize import check_inputs
    from pipeline.studies import optimize

    run = tmp_path / "run"
    cfg = check("optimize", [*SMALL, "robot=long_thigh", "optimize.trials=8", "optimize.top=2", "optimize.final_runs=8",
                             "optimize.verify=[pybullet]", "robust.tolerance_runs=2", "optimize.recordings=2",
                             f"hydra.run.dir={run}"], check_inputs)  # `python -m pipeline.optimize`'s checks
    optimize.write(run, optimize.run(cfg, run))  # and its study
    report = (run / "optimize.md").read_text()
    assert "## The winner in each engine" in report and "| pybullet |" in report
    assert "- What limited it: budget 8 trials, 1% of the default study's 700" in report
    start = composed(*SMALL, "robot=long_thigh")
    winner = merge_setting(composed(*SMALL), run / "best.yaml", "best.yaml")  # onto Table 1's robot
    assert winner.robot.name == "long_thigh-optimize-seed0"
    assert (winner.robot.thigh.height, winner.robot.shank.height, winner.robot.foot.mass) == (136.5, 73.125, 25.0)
    finalists = pd.read_csv(run / "finalists.csv")
    study = optuna.load_study(study_name="optimize", storage=f"sqlite:///{run / 'optimize.db'}")
    chosen = study.trials[int(finalists.loc[0, "trial"])].params
    found = search_values(winner, start.search)  # best.yaml holds every searched key of the winner
    assert all(found[k] == pytest.approx(v, abs=1e-9) for k, v in chosen.items())
    again = opt.ensemble_of(winner, winner, 8, start.optimize.final_seed)
    assert (again["runs"], again["successes"]) == (finalists.loc[0, "runs"], finalists.loc[0, "successes"])


def test_a_kill_inside_the_first_batch_asks_its_trials_again_with_their_own_parameters(tmp_path):
    """What kill -9 leaves in the storage: the first batch asked and RUNNING, trial 0 the configured robot."""
    cfg = composed(*SMALL, "optimize.trials=4")
    killed = opt.open_study(cfg, tmp_path, log=lambda _: None)
    killed.enqueue_trial(opt.start_values(cfg))
    asked = [killed.ask(opt.distributions(cfg.search)) for _ in range(cfg.optimize.batch)]
    lines: list[str] = []
    study, before = opt.search(cfg, tmp_path, log=lines.append)
    assert before == 0
    trials = study.trials
    assert [t.state for t in trials[:4]] == [optuna.trial.TrialState.FAIL] * 4
    again = trials[4:8]
    assert [t.params for t in again] == [t.params for t in asked]  # the same points, in the same order
    assert again[0].params == pytest.approx(opt.start_values(cfg))  # the configured robot is evaluated
    assert all(t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED) for t in again)
    assert len(opt.finished(study)) == 4 and len(trials) == 8  # nothing else was asked
    assert lines[0] == ("optimize: 4 trial(s) of an interrupted run (0, 1, 2, 3) marked FAIL; "
                        "asked again with their own parameters as trials 4, 5, 6, 7")


def test_importances_of_a_study_whose_trials_all_scored_alike_are_empty(tmp_path):
    """fANOVA has no variance to split when every trial's first rung gave the same p_low (e.g. no success)."""
    cfg = composed(*SMALL)
    study = optuna.create_study(direction="maximize")
    dists = opt.distributions(cfg.search)
    for seed in range(3):
        params = optuna.samplers.RandomSampler(seed=seed).sample_independent
        point = {name: params(study, None, name, d) for name, d in dists.items()}
        study.add_trial(optuna.trial.create_trial(params=point, distributions=dists, value=0.0,
                                                  intermediate_values={4: 0.0}))
    assert opt.importances(study, cfg).empty


def test_a_trial_whose_interval_lies_below_the_best_p_low_is_stopped_and_one_reaching_above_it_is_not(monkeypatch):
    """Two trials successive halving keeps at the first rung (one alone, then the better of two), after a trial
    of 8/8: 0/4 (p_high 0.49, below the best p_low 0.68) is stopped; 3/4 (p_low 0.30, p_high 0.95) runs on."""
    cfg = composed("optimize.rungs=[4,8]", "optimize.batch=2", "robust=quick")
    study = optuna.create_study(direction="maximize", pruner=optuna.pruners.SuccessiveHalvingPruner(
        min_resource=4, reduction_factor=2))
    start = opt.start_values(cfg)
    best = wilson(8, 8)[0]
    study.add_trial(optuna.trial.create_trial(params=start, distributions=opt.distributions(cfg.search), value=best,
                                              user_attrs={"runs": 8, "successes": 8}))
    for _ in range(2):
        study.enqueue_trial(start)
    outcomes = {0: ["too_low"] * 8, 1: ["success"] * 3 + ["fell"] + ["success"] * 4}  # per trial of the batch

    def synthetic(_cfg, work, _rc) -> list[tuple[list[str], np.ndarray, np.ndarray]]:
        order: Iterator[int] = iter(range(2)) if len(work) == 2 else iter([1])
        return [(outcomes[i][a:b], np.full(b - a, 150.0), np.full(b - a, np.nan))
                for i, (_, a, b) in zip(order, work, strict=True)]

    monkeypatch.setattr(opt, "run_ensembles", synthetic)
    opt.run_batch(cfg, study, 2)
    hopeless, kept = study.trials[1:]
    assert hopeless.state == optuna.trial.TrialState.PRUNED and hopeless.intermediate_values == {4: 0.0}
    assert wilson(0, 4)[1] < best < wilson(3, 4)[1] and wilson(3, 4)[0] < best
    assert kept.state == optuna.trial.TrialState.COMPLETE and kept.value == wilson(7, 8)[0]
    assert kept.intermediate_values == {4: wilson(3, 4)[0], 8: wilson(7, 8)[0]}
