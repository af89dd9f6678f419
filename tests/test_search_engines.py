"""The search no single engine can fool (`optimize.engines`, `optimize.paired`): MuJoCo alone for the early
rungs, every engine on the same members for the trials that reach `engine_rung`, the worst engine's p_low
as the value, and a paired test before a trial becomes the incumbent."""

from __future__ import annotations

import pytest
from scipy.stats import binomtest

from pipeline.cli import UsageError, check
from pipeline.config import ConfigError, OptimizeStudyConfig, register_schemas
from pipeline.optimize import check_inputs
from pipeline.studies.optimize import search as opt
from tests.conftest import ONE_ENGINE_STUDY

SMALL = ["optimize.rungs=[4,8]", "optimize.batch=4", "robust=quick", "executor.n_jobs=1", *ONE_ENGINE_STUDY]


def composed(*overrides: str) -> OptimizeStudyConfig:
    register_schemas()
    return check("optimize", list(overrides), writes_run_dir=False)


@pytest.mark.parametrize(("ours", "theirs"), [("1110", "0000"), ("1111000011", "0111100000"), ("0101", "1010"),
                                              ("11111111", "11111111"), ("1100", "0011")])
def test_paired_p_is_the_one_sided_exact_mcnemar_test(ours, theirs):
    only_ours = sum(a > b for a, b in zip(ours, theirs, strict=True))
    only_theirs = sum(a < b for a, b in zip(ours, theirs, strict=True))
    expected = (binomtest(only_ours, only_ours + only_theirs, 0.5, alternative="greater").pvalue
                if only_ours else 1.0)
    assert opt.paired_p(ours, theirs) == pytest.approx(expected)


def test_engine_settings_are_checked_in_one_line():
    with pytest.raises(UsageError) as err:
        check("optimize", ["optimize.rungs=[4,8]", "optimize.engine_rung=6"], writes_run_dir=False)
    assert "optimize.engine_rung=6: must be 0 (the last rung) or one of optimize.rungs=[4, 8]" in str(err.value)
    with pytest.raises(ConfigError) as named:
        check_inputs(composed("optimize.engines=[mujoco]"))
    assert str(named.value).startswith("optimize.engines=['mujoco']: must not name sim.engine=mujoco")


@pytest.mark.slow  # about 10 s of CPU: two small studies, one of them in pybullet too
def test_every_engine_for_the_trials_that_reach_the_engine_rung(tmp_path):
    from pipeline.sim.engine_specs import engine_sim

    base = composed(*SMALL, "optimize.trials=4")
    ours = composed(*SMALL, "optimize.trials=4", "optimize.engines=[pybullet]", "optimize.paired=true")
    sims = {"pybullet": engine_sim("pybullet")}
    alone = opt.search(base, tmp_path / "alone", log=lambda _: None)[0]
    study = opt.search(ours, tmp_path / "both", log=lambda _: None, engine_sims=sims)[0]
    # the same sampler seed and the same members: the first batch's rung-4 values are MuJoCo's alone
    first, before = ({t.number: t.intermediate_values[4] for t in s.trials if 4 in t.intermediate_values}
                     for s in (study, alone))
    assert first == before and len(opt.finished(alone)) == len(opt.finished(study)) == 4
    complete = opt.valid_complete(study)
    assert complete
    for t in complete:
        by_engine = t.user_attrs["p_low_by_engine"]
        assert set(by_engine) == {"mujoco", "pybullet"} and t.value == min(by_engine.values())
        assert len(t.user_attrs["landed"]) == 8
    for t in study.trials:
        if t.state.name == "PRUNED":
            assert "p_low_by_engine" not in t.user_attrs  # pruned at rung 4: MuJoCo only
    chain = [t for t in complete if t.user_attrs[opt.INCUMBENT]]
    assert chain[0].user_attrs["paired_p"] == 0.0  # the first complete trial starts the chain
    assert all(t.user_attrs["paired_p"] < ours.optimize.paired_alpha for t in chain)
    assert {t.number for t in opt.top_trials(study, 5)} <= {t.number for t in chain}


def test_the_default_study_searches_a_builder_s_tolerances_in_every_engine_of_the_search():
    cfg = composed()
    assert [str(e) for e in cfg.optimize.engines] == ["pybullet", "ode"] and cfg.optimize.paired
    assert (cfg.robust.pulley_tol, cfg.robust.tension_rel, cfg.robust.mass_rel, cfg.robust.crouch_tol) == \
        (1.0, 0.10, 0.10, 1.0)
    assert cfg.robot.name == "optimize-seed0" and cfg.actuator.tension != 10.0  # it starts at best.yaml's robot
    mujoco_only = composed("robust=default", "optimize.engines=[]", "optimize.paired=false", "~optimized",
                           "optimize.trials=1500")
    assert mujoco_only.robust.pulley_tol == 0.5 and not mujoco_only.optimize.engines  # the study of best.yaml
    assert (mujoco_only.robot.name, mujoco_only.actuator.tension) == ("paper", 10.0)


@pytest.mark.parametrize("entry", ["optimize", "margin"])
def test_a_start_chosen_twice_says_to_choose_it_without_the_plus(entry):
    with pytest.raises(UsageError) as err:
        check(entry, ["+optimized=best"], writes_run_dir=False)
    assert str(err.value) == ("optimized=best: this config's defaults already choose optimized: choose another "
                              "without the +, optimized=<name>")
    assert check(entry, ["optimized=best"], writes_run_dir=False).robot.name == "optimize-seed0"


def test_the_verdict_names_the_engines_it_was_searched_in_and_those_held_out():
    import pandas as pd

    from pipeline.studies.optimize.report import answer

    def engines(*successes: int) -> pd.DataFrame:
        from pipeline.ensembles.ensemble import wilson

        rows = [(e, k, *wilson(k, 512)) for e, k in zip(["mujoco", "pybullet", "ode", "drake"], successes, strict=True)]
        return pd.DataFrame([{"engine": e, "runs": 512, "successes": k, "p_success": k / 512, "p_low": lo,
                              "p_high": hi} for e, k, lo, hi in rows])

    searched = ["mujoco", "pybullet", "ode"]
    assert answer(engines(476, 467, 493, 490), searched).startswith("**A robot that lands**: ")
    held_out = answer(engines(476, 467, 493, 361), searched)
    assert held_out.startswith("**A robot that lands in the engines it was searched in**")
    assert "Not in the engines no trial saw: drake 361/512 = 0.71" in held_out and "mujoco 476/512" in held_out
    assert answer(engines(453, 475, 455, 361), searched).startswith("**No robot found that lands reliably**")


def test_every_engine_of_a_margin_or_a_search_steps_at_the_command_s_timestep(monkeypatch, tmp_path):
    """`sim.dt=0.0005` reaches every engine, each with its own other settings: the margin and the search ran the
    other engines at their own file's 1 ms while the command said 0.5 ms."""
    from pipeline.studies.margin import study as margin
    from pipeline.studies.optimize import study as optimize

    seen: dict[str, float] = {}

    def specs_only(specs, *_args):
        seen.update({e: spec.dt for e, spec in specs.items()})
        raise StopIteration  # the specs are what this test reads

    monkeypatch.setattr(margin, "margin_runs", specs_only)
    with pytest.raises(StopIteration):
        margin.run_margin(composed("sim.dt=0.0005", "margin.engines=[mujoco,pybullet,ode,drake]"), "", lambda _: None)
    assert seen == dict.fromkeys(("mujoco", "pybullet", "ode", "drake"), 0.0005)

    def sims_only(_cfg, _out, _log, engine_sims):
        seen.clear()
        seen.update({e: sim.dt for e, sim in engine_sims.items()})
        raise StopIteration

    monkeypatch.setattr(optimize.opt, "search", sims_only)
    with pytest.raises(StopIteration):
        optimize.run_optimization(composed("sim.dt=0.0005", "optimize.engines=[pybullet,ode]"), tmp_path,
                                  lambda _: None)
    assert seen == {"pybullet": 0.0005, "ode": 0.0005}
