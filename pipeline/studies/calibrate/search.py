"""Calibration: Optuna's TPE over the unknowns' plausible ranges, for the setting whose sweep comes
closest to the paper (`pipeline.unknowns.objective`: count, Table 2 means, cluster sizes).

Each trial is one cached sweep of `cfg.grid` (a coarse grid in a fast engine). The study lives in an SQLite
file in the run directory: running the same command again resumes it (a trial killed mid-sweep is run again
with the same setting, its finished chunks reused). The first trial is the default setting (the second,
with `calibrate.start_from`, a stored best). The best few are re-run on a finer grid (`calibrate.rerun_step`)
and in a second engine. `report.write_calibration` writes calibration.md, calibration_trials.csv, best.yaml
(pass back with `+calibrated=best` once copied to conf/calibrated/), the grid-equivalent best_pipeline.yaml for
`python -m pipeline`, and Optuna's plots.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import optuna
import pandas as pd
from omegaconf import OmegaConf

from pipeline.config import GridConfig, SimConfig, StudyConfig, UnknownConfig
from pipeline.config.sim import block
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.execution.runner import Runner
from pipeline.unknowns import Sweep, Terms, active_unknowns, apply, choice_label, engine_config, objective, sweep


def searched(cfg: StudyConfig) -> dict[str, UnknownConfig]:
    """The unknowns the calibration searches: `calibrate.search` (all active ones if null; a validated
    config names only unknowns its engine reads)."""
    active = active_unknowns(cfg)
    names = cfg.calibrate.search
    return active if names is None else {n: active[n] for n in names}


def rerun_sweeps(cfg: StudyConfig, second_engine: object | None) -> list[tuple[str, GridConfig]]:
    """The sweeps each re-run trial gets, as (engine, grid): the finer grid (`calibrate.rerun_step`) in
    its engine, both grids in the second engine; none that repeats the trial itself."""
    engine = str(cfg.sim.engine)
    step = cfg.rerun_step()
    grids = [cfg.grid] + ([replace(cfg.grid, step=step)] if step != cfg.grid.step else [])
    engines = [engine] + ([str(second_engine)] if second_engine is not None and str(second_engine) != engine else [])
    return [(e, g) for e in engines for g in grids if not (e == engine and g is cfg.grid)]


def plan(cfg: StudyConfig, second_engine: object | None) -> str:
    """What the study simulates and roughly how long that takes on this machine, said before it starts."""
    c, engine, native = cfg.calibrate, str(cfg.sim.engine), str(cfg.tendon.model) == "wire"
    search = cfg.grid.designs()
    trials = 1 if c.evaluate else c.trials
    text = (f"{'one evaluation' if c.evaluate else f'{trials} trials'} of {search:,} designs in {engine} "
            f"({duration(sweep_seconds(trials * search, engine, cfg.sim.dt, cfg.executor, native))})")
    if c.evaluate or not (c.rerun and c.top):
        return text
    designs: dict[str, int] = {}
    for e, grid in rerun_sweeps(cfg, second_engine):
        designs[e] = designs.get(e, 0) + c.top * grid.designs()
    seconds = sum(sweep_seconds(n, e, cfg.sim.dt, cfg.executor, native) for e, n in designs.items())
    step = cfg.rerun_step()
    which = "" if c.rerun_step is not None else f", half the search grid's {cfg.grid.step:g} mm,"
    return (f"{text}; then the best {c.top} re-run on the {step:g} mm grid{which} and in the second engine: "
            f"{' + '.join(f'{n:,} designs in {e}' for e, n in designs.items()) or 'nothing new'} "
            f"({duration(seconds)}; calibrate.rerun_step sets that grid, =1.5 the paper's, "
            "calibrate.rerun=false skips it)")


def default_setting(cfg: StudyConfig) -> dict[str, Any]:
    """The unknowns as the config sets them (the default study), clipped into their ranges; an engine
    setting left null counts at the value the engine uses (its settings' `effective`)."""
    conf = OmegaConf.structured(cfg)
    settings, prefix = block(cfg.sim), f"sim.{cfg.sim.engine}."
    out = {}
    for name, u in searched(cfg).items():
        value = OmegaConf.select(conf, u.key)
        if value is None and u.key.startswith(prefix) and hasattr(settings, "effective"):
            value = settings.effective(u.key.removeprefix(prefix), cfg.sim.dt)
        if u.choices is not None:
            value = choice_label(value)
            if value in [choice_label(c) for c in u.choices]:
                out[name] = value
        elif value is not None:
            out[name] = float(min(max(float(value), u.low), u.high))
    return out


def suggest(trial: optuna.Trial, unknowns: dict[str, UnknownConfig]) -> dict[str, Any]:
    setting = {}
    for name, u in unknowns.items():
        if u.choices is not None:
            setting[name] = trial.suggest_categorical(name, [choice_label(c) for c in u.choices])
        else:
            setting[name] = trial.suggest_float(name, float(u.low), float(u.high), log=bool(u.log))
    return setting


def evaluate(runner: Runner, cfg: StudyConfig, setting: dict[str, Any], name: str = "trial") -> tuple[Sweep, Terms]:
    """One sweep under `setting` and its objective terms."""
    trial_cfg = apply(cfg, setting)
    result = sweep(runner, trial_cfg, name, cfg.calibrate.sweep_chunk)
    return result, objective(result, trial_cfg)


def open_study(cfg: StudyConfig, out: Path, start_from: StudyConfig | None = None, log=print) -> optuna.Study:
    """The study in `out/<storage>` (created or resumed); a trial left RUNNING by a killed run is marked
    failed and its setting queued again."""
    c = cfg.calibrate
    storage = f"sqlite:///{(out / c.storage).resolve()}"
    study = optuna.create_study(study_name=c.study_name, storage=storage, load_if_exists=True, direction="minimize",
                                sampler=optuna.samplers.TPESampler(seed=c.seed))
    stale = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.RUNNING]
    for t in stale:
        study._storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
        study.enqueue_trial(t.params)
        log(f"[calibrate] trial {t.number} was interrupted: marked failed, its setting queued again")
    if not study.get_trials(deepcopy=False):
        study.enqueue_trial(default_setting(cfg), user_attrs={"default": True})
        if start_from is not None:  # e.g. an earlier study's best over fewer unknowns, the new ones at defaults
            study.enqueue_trial(default_setting(start_from), user_attrs={"start_from": c.start_from})
    return study


def completed(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    return [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.COMPLETE]


@dataclass(frozen=True)
class Evaluation:
    """`calibrate.evaluate`: the composed config as one trial, no search (checks a stored best.yaml)."""

    cfg: StudyConfig
    terms: Terms
    table2: pd.DataFrame


@dataclass(frozen=True)
class Rerun:
    """One of the best trials' settings swept again on another grid or in another engine."""

    trial: int
    engine: str
    step: float  # the grid's step [mm]
    designs: int
    terms: Terms
    seconds: float
    table2: pd.DataFrame

    def row(self) -> dict[str, Any]:
        """The re-run as one row of a table (and of calibration.json): its numbers and its terms, flat."""
        return {"trial": self.trial, "engine": self.engine, "step": self.step, "designs": self.designs,
                **self.terms.attrs(), "seconds": self.seconds}


@dataclass(frozen=True)
class CalibrationResults:
    """The search: its trials, the best first, the default setting's trial and the best ones' re-runs."""

    cfg: StudyConfig
    study: optuna.Study
    trials: list[optuna.trial.FrozenTrial]  # the complete trials
    best: list[optuna.trial.FrozenTrial]  # the same, lowest objective first
    default: optuna.trial.FrozenTrial | None  # the default setting's trial (None: not in this study)
    reruns: list[Rerun]  # of the best `calibrate.top` trials
    wall_time_s: float


def run_calibration(cfg: StudyConfig, out: Path, second_sim: SimConfig | None = None,
                    start_from: StudyConfig | None = None, log=print) -> CalibrationResults | Evaluation:
    """The search (or, with `calibrate.evaluate`, one evaluation of `cfg`) and its re-runs in `second_sim`'s
    engine (None: none); its study lives in `out`, where the same command resumes it; `start_from`: a stored
    setting tried second."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    c = cfg.calibrate
    log(f"[calibrate] plan: {plan(cfg, second_sim.engine if second_sim is not None else None)}")
    if c.evaluate:
        result, terms = evaluate(runner, cfg, {}, "evaluate")
        return Evaluation(cfg, terms, result.table)
    unknowns = searched(cfg)
    study = open_study(cfg, out, start_from, log)
    remaining = max(0, c.trials - len(completed(study)))
    log(f"[calibrate] {len(unknowns)} unknowns, {len(completed(study))} trials stored, {remaining} to run "
        f"({out / c.storage})")

    def fn(trial: optuna.Trial) -> float:
        setting = suggest(trial, unknowns)
        t0 = time.perf_counter()
        result, terms = evaluate(runner, cfg, setting, f"trial {trial.number}")
        for key, value in terms.attrs().items():
            trial.set_user_attr(key, value)
        trial.set_user_attr("seconds", time.perf_counter() - t0)
        trial.set_user_attr("table2", result.table.to_dict(orient="list"))
        return terms.objective

    def progress(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
        if trial.state != optuna.trial.TrialState.COMPLETE:
            log(f"[calibrate] trial {trial.number}: {trial.state.name}")
            return
        a = Terms.from_attrs(trial.user_attrs)
        log(f"[calibrate] trial {trial.number} ({len(completed(study))}/{c.trials}): objective {trial.value:.3f} "
            f"(count {a.count_term:.2f}, means {a.means_term:.2f}, sizes {a.sizes_term:.2f}; "
            f"{a.successes} successes vs {a.expected:.1f}) best {study.best_value:.3f} "
            f"(trial {study.best_trial.number}) [{trial.user_attrs['seconds']:.1f} s]")

    if remaining:
        study.optimize(fn, n_trials=remaining, callbacks=[progress])
    trials = completed(study)
    best = sorted(trials, key=lambda t: t.value)
    default = next((t for t in trials if t.user_attrs.get("default")), None)
    reruns = [row for t in best[: c.top] for row in rerun(runner, cfg, t, second_sim, log)] if c.rerun else []
    return CalibrationResults(cfg, study, trials, best, default, reruns, time.perf_counter() - start)


def rerun(runner: Runner, cfg: StudyConfig, trial: optuna.trial.FrozenTrial, second_sim: SimConfig | None,
          log) -> list[Rerun]:
    """The trial's setting on the finer grid, in its engine and in the second engine (`second_sim`)."""
    rows = []
    for engine, grid in rerun_sweeps(cfg, second_sim.engine if second_sim is not None else None):
        target = apply(replace(cfg, grid=grid), trial.params)
        if engine != cfg.sim.engine:
            target = engine_config(target, second_sim)
        t0 = time.perf_counter()
        result = sweep(runner, target, f"rerun {trial.number} {engine} step {target.grid.step}",
                       cfg.calibrate.sweep_chunk)
        terms = objective(result, target)
        rows.append(Rerun(trial.number, str(engine), target.grid.step, len(result.outcomes), terms,
                          time.perf_counter() - t0, result.table))
        log(f"[calibrate] re-run trial {trial.number} in {engine} at {target.grid.step} mm: objective "
            f"{terms.objective:.3f}, {terms.successes} successes vs {terms.expected:.1f}")
    return rows
