"""The search for a robot that lands, as a study: the Optuna search, its best trials re-run on members no
trial saw, the winner checked in the other engines, its tolerance radius, the parameters' importances and
a recording of its ensemble members."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import optuna
import pandas as pd

from pipeline.config import OptimizeStudyConfig
from pipeline.ensembles.ensemble import tolerance_curve, tolerance_radius
from pipeline.ensembles.members import record_members
from pipeline.model.design import PARAMETERS
from pipeline.sim.engine_specs import engine_sim
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from pipeline.studies.optimize import search as opt


@dataclass(frozen=True)
class OptimizeResults:
    cfg: OptimizeStudyConfig
    study: optuna.Study
    trials: pd.DataFrame  # every finished trial (`search.trial_table`)
    finalists: pd.DataFrame  # the top trials re-run on final_runs fresh members, best first
    winner: OptimizeStudyConfig  # the finalist of highest p_low, as a config
    engines: pd.DataFrame  # the winner's ensemble row in each engine (the search's first)
    tolerance: pd.DataFrame  # its p per pulley tolerance rho (the search's engine)
    radius: tuple[float, float]  # (certified, estimated) tolerance radius [mm]
    importances: pd.Series
    members: pd.DataFrame  # the recorded members' rows
    recordings: dict[str, bytes]
    search_seconds: float
    trials_run: int  # trials this run finished (the rest came from a resumed study)


def run_optimization(cfg: OptimizeStudyConfig, out: Path, log: Callable[[str], None] = print) -> OptimizeResults:
    """The search (its study kept in `out`, where the same command resumes it) and everything its report reads;
    every other engine the study names (`optimize.verify`, `optimize.engines`) runs with its own settings, at
    sim.dt."""
    o = cfg.optimize
    engine_sims = {str(e): engine_sim(str(e), cfg.sim.dt) for e in (*o.verify, *o.engines)
                   if str(e) != str(cfg.sim.engine)}
    begun = time.perf_counter()
    study, before = opt.search(cfg, out, log, {str(e): engine_sims[str(e)] for e in o.engines})
    seconds = time.perf_counter() - begun
    top = opt.top_trials(study, o.top)
    if not top:
        raise RuntimeError("optimize: no trial ran every rung (raise optimize.trials)")
    log(f"optimize: the best {len(top)} trials again on {o.final_runs} members of seed {o.final_seed}")
    rows = []
    for t in top:
        trial_cfg = opt.trial_config(cfg, t.params)
        rows.append({"trial": t.number, "search_p_low": t.value, "search_runs": t.user_attrs["runs"],
                     **opt.ensemble_of(cfg, trial_cfg, o.final_runs, o.final_seed)})
    finalists = pd.DataFrame(rows).sort_values(["p_low", "p_success", "trial"], ascending=[False, False, True])
    best = int(finalists.iloc[0]["trial"])
    winner = opt.trial_config(cfg, study.trials[best].params)
    engine_rows = [{"engine": str(cfg.sim.engine), **finalists.iloc[0].to_dict()}]
    for name, sim in ((str(e), engine_sims[str(e)]) for e in o.verify if str(e) != str(cfg.sim.engine)):
        log(f"optimize: the winner (trial {best}) in {name}, {o.final_runs} runs")
        engine_rows.append({"engine": name, "trial": best,
                            **opt.ensemble_of(cfg, replace(winner, sim=sim), o.final_runs, o.final_seed)})
    log(f"optimize: the winner's tolerance radius ({len(cfg.robust.tolerance_rhos)} rho x "
        f"{cfg.robust.tolerance_runs} runs)")
    spec = run_spec(winner)
    jumper = Jumper(spec)
    try:
        curve = tolerance_curve(jumper, winner.design, winner.robust)
    finally:
        jumper.close()
    pick = pd.DataFrame([{"label": "optimized", "design_id": best,
                          **{p: getattr(winner.design, p) for p in PARAMETERS}}])
    members, recordings = record_members(spec, replace(winner.robust, recordings=o.recordings), pick)
    return OptimizeResults(
        cfg=cfg, study=study, trials=opt.trial_table(study), finalists=finalists.reset_index(drop=True),
        winner=winner, engines=pd.DataFrame(engine_rows), tolerance=curve,
        radius=tolerance_radius(curve, cfg.robust.p_min), importances=opt.importances(study, cfg),
        members=members, recordings=recordings, search_seconds=seconds, trials_run=len(opt.finished(study)) - before)
