"""The search for a robot that lands: Optuna TPE over `search` (a robot and its design per trial), each
trial's value the Wilson lower bound of its ensemble under the robust group's factors.

A trial runs the members 0..r-1 of its ensemble for each rung r of `optimize.rungs`, reports p_low there
and continues while successive halving keeps it (Optuna's pruner: the best 1/factor of the trials at that
rung) and its interval reaches above the best p_low so far. Trials are asked `optimize.batch` at a time,
their members run side by side on the executor's workers: the same seed and storage give the same study.
The study is an SQLite file: the same command resumes it (trials a killed run left RUNNING are marked
FAIL and asked again at their own parameters).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
import sqlalchemy
from scipy.stats import binom

from pipeline.config import (
    ConfigError,
    OptimizeStudyConfig,
    RobustConfig,
    SearchParameter,
    SimConfig,
    search_values,
    with_search,
)
from pipeline.ensembles.ensemble import COUNTED, run_members, summarise
from pipeline.ensembles.factors import draws, member
from pipeline.execution.executor import map_chunks
from pipeline.execution.interrupts import cause_of, raise_lost_interrupt
from pipeline.runs.simulate import process_jumper
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.spec import RunSpec, run_spec

CHUNK_RUNS = 64  # members per task: the runs of one trial's last rung split over the workers
INVALID = "invalid"  # user attribute of a trial whose parameters make no valid robot (value 0)
INCUMBENT = "incumbent"  # user attribute: a paired test called the trial better than the incumbent before it


@dataclass
class Runs:
    """The runs of one ensemble so far (members 0..n-1)."""

    categories: list[str]
    heights: list[float]
    margins: list[float]

    def add(self, more: tuple[list[str], np.ndarray, np.ndarray]) -> None:
        self.categories += more[0]
        self.heights += [float(h) for h in more[1]]
        self.margins += [float(m) for m in more[2]]

    def row(self, rc: RobustConfig) -> dict[str, Any]:
        return summarise(self.categories, np.array(self.heights), np.array(self.margins), rc)


def distributions(space: dict[str, SearchParameter]) -> dict[str, optuna.distributions.FloatDistribution]:
    return {name: optuna.distributions.FloatDistribution(p.low, p.high, log=p.log) for name, p in space.items()}


def trial_config(cfg: OptimizeStudyConfig, values: dict[str, float]) -> OptimizeStudyConfig:
    """`cfg` with the searched parameters set to `values` (ConfigError if they make no valid robot)."""
    new = with_search(cfg, cfg.search, values)
    OptimizeStudyConfig.trial_checks(new)
    return new


def start_values(cfg: OptimizeStudyConfig) -> dict[str, float]:
    """The configured robot and design as a point of the space (the study's first trial), clipped to it."""
    values = search_values(cfg, cfg.search)
    return {name: min(max(v, cfg.search[name].low), cfg.search[name].high) for name, v in values.items()}


def member_specs(nominal: RunSpec, rc: RobustConfig, start: int, stop: int) -> list[RunSpec]:
    """Members start..stop-1 of the ensemble of `nominal` (the robust group's factors)."""
    columns = draws(rc, stop)
    return [member(nominal, columns, j, rc) for j in range(start, stop)]


def run_chunk(specs: list[RunSpec]) -> tuple[list[str], np.ndarray, np.ndarray]:
    """What a worker runs: category, height [mm] and landing margin [mm] of each run."""
    return run_members(process_jumper(specs[0]), specs)


def run_ensembles(cfg: OptimizeStudyConfig, work: list[tuple[RunSpec, int, int]], rc: RobustConfig
                  ) -> list[tuple[list[str], np.ndarray, np.ndarray]]:
    """Members start..stop-1 of each (nominal, start, stop), on the executor's workers in pieces of at most
    CHUNK_RUNS (a long rung of one trial keeps every worker busy)."""
    chunks, owner = [], []
    for i, (nominal, start, stop) in enumerate(work):
        for a in range(start, stop, CHUNK_RUNS):
            chunks.append(member_specs(nominal, rc, a, min(a + CHUNK_RUNS, stop)))
            owner.append(i)
    pieces = map_chunks(run_chunk, chunks, cfg.executor, isolate=len(chunks) > 1)
    out: list[tuple[list[str], np.ndarray, np.ndarray]] = [([], np.empty(0), np.empty(0)) for _ in work]
    for i, (categories, heights, margins) in zip(owner, pieces, strict=True):
        c, h, m = out[i]
        out[i] = (c + categories, np.concatenate([h, heights]), np.concatenate([m, margins]))
    return out


def ensemble_of(cfg: OptimizeStudyConfig, trial_cfg: OptimizeStudyConfig, runs: int, seed: int) -> dict[str, Any]:
    """One robot's ensemble row (`pipeline.ensembles.ensemble.summarise`) on `runs` members of Sobol seed `seed`."""
    rc = replace(trial_cfg.robust, seed=seed)
    result = Runs([], [], [])
    result.add(run_ensembles(cfg, [(run_spec(trial_cfg), 0, runs)], rc)[0])
    return result.row(rc)


def _write_ahead(connection: Any, _record: Any) -> None:
    """SQLite's write-ahead log, synced at checkpoints: a commit per trial parameter no longer waits for
    the disk (a crash loses at most the last trials, which a resumed run asks again)."""
    cursor = connection.cursor()
    cursor.execute("PRAGMA journal_mode=WAL")
    cursor.execute("PRAGMA synchronous=NORMAL")
    cursor.close()


def open_study(cfg: OptimizeStudyConfig, out: Path, log: Callable[[str], None] = print) -> optuna.Study:
    """The study in `out/<storage>` (created or resumed); trials left RUNNING by a killed run become FAIL."""
    o = cfg.optimize
    rungs = [int(r) for r in o.rungs]
    factor = rungs[1] // rungs[0] if len(rungs) > 1 else 2
    out.mkdir(parents=True, exist_ok=True)
    storage = optuna.storages.RDBStorage(f"sqlite:///{(out / o.storage).resolve()}")
    sqlalchemy.event.listen(storage.engine, "connect", _write_ahead)
    storage.engine.dispose()  # the connections made so far lack the pragmas
    study = optuna.create_study(
        study_name=o.study_name, storage=storage, load_if_exists=True, direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=int(o.seed)),
        pruner=optuna.pruners.SuccessiveHalvingPruner(min_resource=rungs[0], reduction_factor=factor))
    stale = [t for t in study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.RUNNING]
    for t in stale:  # each asked again at its own point (trial 0 is the configured robot, the search's start)
        study.enqueue_trial(t.params)  # first: a kill in between leaves it RUNNING, asked again next time
        study._storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
    if stale:
        again = study.get_trials(deepcopy=False)[-len(stale):]
        log(f"optimize: {len(stale)} trial(s) of an interrupted run ({', '.join(str(t.number) for t in stale)}) "
            f"marked FAIL; asked again with their own parameters as trials {', '.join(str(t.number) for t in again)}")
    return study


def finished(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The trials that count towards `optimize.trials`: complete (incl. invalid) and pruned."""
    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return study.get_trials(deepcopy=False, states=states)


def _record(trial: optuna.Trial, row: dict[str, Any]) -> None:
    for key in ("runs", "successes", "p_success", "p_low", "p_high", "height_median",
                *(f"n_{c}" for c in COUNTED), "n_other"):
        value = row[key]
        trial.set_user_attr(key, None if isinstance(value, float) and math.isnan(value) else value)


def run_batch(cfg: OptimizeStudyConfig, study: optuna.Study, size: int,
              engine_sims: dict[str, SimConfig] | None = None) -> None:
    """Ask `size` trials, run each rung of the ensembles of those still kept, tell their ends. From
    `optimize.engine_rung` on, a trial's members run in every engine of `engine_sims` too (the same members)
    and its value is the worst engine's p_low."""
    space = distributions(cfg.search)
    asked = [study.ask(space) for _ in range(size)]
    own, others = str(cfg.sim.engine), dict(engine_sims or {})
    alive: list[Candidate] = []
    for trial in asked:
        try:
            alive.append(Candidate(trial, trial_specs(cfg, trial_config(cfg, trial.params), others)))
        except ConfigError as err:  # a combination no robot has (each range alone was checked)
            trial.set_user_attr(INVALID, str(err))
            study.tell(trial, 0.0)
    rc = cfg.robust
    incumbent = max((t.value for t in top_trials(study, 1)), default=0.0)
    rungs = [int(r) for r in cfg.optimize.rungs]
    every_from = cfg.optimize.engine_rung or rungs[-1]
    for rung in rungs:
        if not alive:
            break
        engines = [own, *others] if rung >= every_from else [own]
        work = [(c, e) for e in engines for c in alive]  # engine by engine: a worker keeps its engine
        results = run_ensembles(cfg, [(c.specs[e], len(c.runs[e].categories), rung) for c, e in work], rc)
        for (c, e), more in zip(work, results, strict=True):
            c.runs[e].add(more)
        kept = []
        for c in alive:
            row = c.worst(engines, rc)
            c.trial.report(row["p_low"], rung)
            _record(c.trial, row)
            if len(engines) > 1:
                c.trial.set_user_attr("p_low_by_engine", {e: c.runs[e].row(rc)["p_low"] for e in engines})
            # halving keeps the best of each rung; a trial whose interval lies below the best p_low so far
            # cannot win however many runs it gets (and ties at p_low 0 would keep it)
            hopeless = row["p_high"] < incumbent
            if rung < rungs[-1] and (hopeless or c.trial.should_prune()):
                study.tell(c.trial, state=optuna.trial.TrialState.PRUNED)
            else:
                kept.append(c)
        alive = kept
    for c in alive:
        if cfg.optimize.paired:
            _paired_verdict(study, c, [own, *others], cfg.optimize.paired_alpha)
        study.tell(c.trial, c.worst([own, *others], rc)["p_low"])


@dataclass
class Candidate:
    """A trial being run: its run in each engine and the runs so far per engine."""

    trial: optuna.Trial
    specs: dict[str, RunSpec]
    runs: dict[str, Runs] = field(init=False)

    def __post_init__(self) -> None:
        self.runs = {e: Runs([], [], []) for e in self.specs}

    def worst(self, engines: list[str], rc: RobustConfig) -> dict[str, Any]:
        """The row of the engine of lowest p_low among `engines` (ties: the first)."""
        rows = [self.runs[e].row(rc) for e in engines]
        return min(rows, key=lambda r: r["p_low"])

    def landed(self, engines: list[str]) -> str:
        """Per member, '1' if it succeeded in every engine (over the members all engines ran)."""
        n = min(len(self.runs[e].categories) for e in engines)
        return "".join("1" if all(self.runs[e].categories[j] == SUCCESS for e in engines) else "0" for j in range(n))


def trial_specs(cfg: OptimizeStudyConfig, trial_cfg: OptimizeStudyConfig, engine_sims: dict[str, SimConfig]
                ) -> dict[str, RunSpec]:
    """A trial's run in the search's engine and in each other engine (with that engine's own settings)."""
    return {str(cfg.sim.engine): run_spec(trial_cfg),
            **{e: run_spec(replace(trial_cfg, sim=sim)) for e, sim in engine_sims.items()}}


def paired_p(ours: str, theirs: str) -> float:
    """One-sided exact McNemar test on the members both ran ('1' landed): the probability of at least as
    many members landing for us only, among the members where exactly one of the two landed, if neither
    were better."""
    n = min(len(ours), len(theirs))
    only_ours = sum(a == "1" and b == "0" for a, b in zip(ours[:n], theirs[:n], strict=True))
    only_theirs = sum(a == "0" and b == "1" for a, b in zip(ours[:n], theirs[:n], strict=True))
    return float(binom.sf(only_ours - 1, only_ours + only_theirs, 0.5)) if only_ours else 1.0


def incumbent_trial(study: optuna.Study) -> optuna.trial.FrozenTrial | None:
    """The last trial a paired test called better than the one before it (None: none yet)."""
    chain = [t for t in valid_complete(study) if t.user_attrs.get(INCUMBENT)]
    return max(chain, key=lambda t: t.number, default=None)


def _paired_verdict(study: optuna.Study, c: Candidate, engines: list[str], alpha: float) -> None:
    """Whether the trial becomes the incumbent: the first complete trial does; a later one if, on the same
    members, it lands in every engine significantly more often than the incumbent (`paired_p` < alpha)."""
    landed = c.landed(engines)
    c.trial.set_user_attr("landed", landed)
    best = incumbent_trial(study)
    p = 0.0 if best is None else paired_p(landed, best.user_attrs["landed"])
    c.trial.set_user_attr("paired_p", p)
    c.trial.set_user_attr(INCUMBENT, p < alpha)


def search(cfg: OptimizeStudyConfig, out: Path, log: Callable[[str], None] = print,
           engine_sims: dict[str, SimConfig] | None = None) -> tuple[optuna.Study, int]:
    """Run (or resume) the study until `optimize.trials` trials have finished; (the study, how many had
    finished before this run). `engine_sims`: the settings of each engine of `optimize.engines`. Ctrl-C
    stops it with the finished trials stored."""
    study = open_study(cfg, out, log)
    o = cfg.optimize
    if not study.trials:
        study.enqueue_trial(start_values(cfg))  # the configured robot first: the search starts from it
    begun, at_start = time.perf_counter(), len(finished(study))
    if at_start:
        log(f"optimize: resuming {o.study_name} at {at_start} of {o.trials} trials")
    try:
        while (count := len(finished(study))) < o.trials:
            run_batch(cfg, study, min(o.batch, o.trials - count), engine_sims)
            raise_lost_interrupt()
            log(progress_line(study, at_start, begun, o.trials))
    except (KeyboardInterrupt, optuna.exceptions.StorageInternalError) as err:
        if cause_of(err, KeyboardInterrupt) is None:  # a Ctrl-C inside a commit comes back as the storage's error
            raise
        raise KeyboardInterrupt(f"{len(finished(study))} finished trials are stored in "
                                f"{out / o.storage}") from None
    return study, at_start


def valid_complete(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The trials that ran every rung (not those told 0 for making no robot)."""
    return [t for t in finished(study) if t.state == optuna.trial.TrialState.COMPLETE and INVALID not in t.user_attrs]


def progress_line(study: optuna.Study, at_start: int, begun: float, total: int) -> str:
    """Trials done, the best p_low so far and the time left at this run's pace."""
    count = len(finished(study))
    elapsed = time.perf_counter() - begun
    pace = elapsed / max(count - at_start, 1)
    complete = valid_complete(study)
    best = max(complete, key=lambda t: t.value, default=None)
    best_text = (f"best p_low {best.value:.3f} (trial {best.number}, {best.user_attrs['successes']}/"
                 f"{best.user_attrs['runs']})" if best is not None else "no complete trial yet")
    return (f"optimize: {count}/{total} trials, {len(complete)} ran every rung; {best_text}; "
            f"{elapsed:.0f} s, ~{pace * (total - count):.0f} s left")


def trial_table(study: optuna.Study) -> pd.DataFrame:
    """One row per finished trial: number, state, parameters and its ensemble's numbers at its last rung."""
    rows = []
    for t in finished(study):
        rows.append({"trial": t.number, "state": t.state.name.lower(), "value": t.value, **t.params,
                     **{k: v for k, v in t.user_attrs.items()}})
    return pd.DataFrame(rows)


def top_trials(study: optuna.Study, n: int) -> list[optuna.trial.FrozenTrial]:
    """The n complete trials of highest value (ties: more successes, then the earlier trial); with paired
    tests (`optimize.paired`), among the trials they called better than their incumbent."""
    valid = valid_complete(study)
    pool = [t for t in valid if t.user_attrs.get(INCUMBENT)] or valid
    return sorted(pool, key=lambda t: (-t.value, -t.user_attrs.get("successes", 0), t.number))[:n]


def importances(study: optuna.Study, cfg: OptimizeStudyConfig) -> pd.Series:
    """Each parameter's fANOVA importance for the value every valid trial has: p_low at the first rung."""
    first, space = int(cfg.optimize.rungs[0]), cfg.search
    view = optuna.create_study(direction="maximize")
    dists = distributions(space)
    for t in finished(study):
        if first in t.intermediate_values:
            view.add_trial(optuna.trial.create_trial(params=t.params, distributions=dists,
                                                     value=t.intermediate_values[first]))
    if len({t.value for t in view.trials}) < 2:  # fANOVA needs some variance to share out
        return pd.Series(dtype=float)
    evaluator = optuna.importance.FanovaImportanceEvaluator(seed=int(cfg.optimize.seed))
    return pd.Series(optuna.importance.get_param_importances(view, evaluator=evaluator))

