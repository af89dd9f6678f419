"""Calibration: Optuna's TPE over the unknowns' plausible ranges, for the setting whose sweep comes
closest to the paper (`pipeline.unknowns.objective`: count, Table 2 means, cluster sizes).

Each trial is one cached sweep of `cfg.grid` (a coarse grid in a fast engine). The study lives in an SQLite
file in the run directory: running the same command again resumes it (a trial killed mid-sweep is run again
with the same setting, its finished chunks reused). The first trial is the default setting (the second,
with `calibrate.start_from`, a stored best). The best few are re-run on a finer grid (`calibrate.rerun_step`)
and in a second engine. Writes calibration.md, calibration_trials.csv, best.yaml (pass back with
`+calibrated=best` once copied to conf/calibrated/), the grid-equivalent best_pipeline.yaml for
`python -m pipeline`, and Optuna's plots.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
from omegaconf import OmegaConf

from pipeline.atomic import atomic_write
from pipeline.config import GridConfig, SimConfig, StudyConfig, UnknownConfig
from pipeline.config.sim import block
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.execution.runner import Runner
from pipeline.model import paper
from pipeline.model.design import PARAMETERS
from pipeline.outputs.figures.canvas import pyplot
from pipeline.outputs.markdown import markdown_table
from pipeline.unknowns import (
    Sweep,
    active_unknowns,
    apply,
    choice_label,
    engine_config,
    grid_equivalent,
    objective,
    setting_yaml,
    sweep,
)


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


def evaluate(runner: Runner, cfg: StudyConfig, setting: dict[str, Any], name: str = "trial") -> tuple[Sweep, dict]:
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


def run_calibration(cfg: StudyConfig, out: Path, second_sim: SimConfig | None = None,
                    start_from: StudyConfig | None = None, log=print) -> dict:
    """The search (or, with `calibrate.evaluate`, one evaluation of `cfg`), its re-runs in `second_sim`'s
    engine (None: none), and every file of it in `out`; `start_from`: a stored setting tried second."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    c = cfg.calibrate
    log(f"[calibrate] plan: {plan(cfg, second_sim.engine if second_sim is not None else None)}")
    if c.evaluate:
        return evaluate_only(runner, cfg, out, log)
    unknowns = searched(cfg)
    study = open_study(cfg, out, start_from, log)
    remaining = max(0, c.trials - len(completed(study)))
    log(f"[calibrate] {len(unknowns)} unknowns, {len(completed(study))} trials stored, {remaining} to run "
        f"({out / c.storage})")

    def fn(trial: optuna.Trial) -> float:
        setting = suggest(trial, unknowns)
        t0 = time.perf_counter()
        result, terms = evaluate(runner, cfg, setting, f"trial {trial.number}")
        for key, value in terms.items():
            trial.set_user_attr(key, value)
        trial.set_user_attr("seconds", time.perf_counter() - t0)
        trial.set_user_attr("table2", result.table.to_dict(orient="list"))
        return terms["objective"]

    def progress(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
        a = trial.user_attrs
        if trial.state != optuna.trial.TrialState.COMPLETE:
            log(f"[calibrate] trial {trial.number}: {trial.state.name}")
            return
        log(f"[calibrate] trial {trial.number} ({len(completed(study))}/{c.trials}): objective {trial.value:.3f} "
            f"(count {a['count_term']:.2f}, means {a['means_term']:.2f}, sizes {a['sizes_term']:.2f}; "
            f"{int(a['successes'])} successes vs {a['expected']:.1f}) best {study.best_value:.3f} "
            f"(trial {study.best_trial.number}) [{a['seconds']:.1f} s]")

    if remaining:
        study.optimize(fn, n_trials=remaining, callbacks=[progress])
    trials = completed(study)
    best = sorted(trials, key=lambda t: t.value)
    default = next((t for t in trials if t.user_attrs.get("default")), None)
    table = trial_table(trials)
    atomic_write(out / "calibration_trials.csv", lambda tmp: table.to_csv(tmp, index=False))
    header = (f"Calibrated setting: trial {best[0].number} of study '{c.study_name}', objective "
              f"{best[0].value:.6f}\non grid step {cfg.grid.step} mm, engine {cfg.sim.engine}. Written by "
              "python -m pipeline.calibrate.")
    atomic_write(out / "best.yaml", lambda tmp: tmp.write_text(setting_yaml(cfg, best[0].params, header)))
    atomic_write(out / "best_pipeline.yaml",
                 lambda tmp: tmp.write_text(pipeline_yaml(cfg, best[0].params, header)))
    reruns = []
    if c.rerun:
        for t in best[: c.top]:
            reruns.extend(rerun(runner, cfg, t, second_sim, log))
    plots(study, out, log)
    wall = time.perf_counter() - start
    summary = {"trials": len(trials), "best_trial": best[0].number, "best_value": best[0].value,
               "best_params": best[0].params, "best_terms": {k: v for k, v in best[0].user_attrs.items()
                                                            if k != "table2"},
               "default_value": default.value if default else None, "wall_time_s": wall,
               "reruns": [{k: v for k, v in r.items() if k != "table2"} for r in reruns]}
    atomic_write(out / "calibration.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2, default=str)))
    write_report(out / "calibration.md", cfg, trials, best, default, reruns, wall)
    log(f"[calibrate] {out / 'calibration.md'}: best objective {best[0].value:.4f} (trial {best[0].number}), "
        f"default {default.value if default else math.nan:.4f}; {len(trials)} trials, {wall:.1f} s")
    return summary


def pipeline_yaml(cfg: StudyConfig, setting: dict[str, Any], header: str) -> str:
    """`best.yaml` for `python -m pipeline` (whose schema has no frame): the frame folded into the grid box.
    The sweep then simulates the same designs; its tables are in our frame (the paper's plus the offset)."""
    frame_keys = {n for n in setting if cfg.unknowns[n].key.startswith("frame.")}
    rest = {n: v for n, v in setting.items() if n not in frame_keys}
    text = setting_yaml(cfg, rest, header + "\nFor python -m pipeline: the frame is folded into the grid box.")
    frame = apply(cfg, setting).frame
    box = grid_equivalent(frame, cfg.grid)
    if frame.flip_x:
        text += "# flip_x: x is mirrored, so the tables' x_h, x_k are the negated paper coordinates\n"
    text += OmegaConf.to_yaml({"grid": box})
    return text


def rerun(runner: Runner, cfg: StudyConfig, trial: optuna.trial.FrozenTrial, second_sim: SimConfig | None,
          log) -> list[dict]:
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
        rows.append({"trial": trial.number, "engine": str(engine), "step": target.grid.step,
                     "designs": len(result.outcomes), **terms, "seconds": time.perf_counter() - t0,
                     "table2": result.table})
        log(f"[calibrate] re-run trial {trial.number} in {engine} at {target.grid.step} mm: objective "
            f"{terms['objective']:.3f}, {int(terms['successes'])} successes vs {terms['expected']:.1f}")
    return rows


def evaluate_only(runner: Runner, cfg: StudyConfig, out: Path, log) -> dict:
    """The composed config as one trial (no search): its objective, for checking a stored best.yaml
    (`+calibrated=<name>` or `calibrate.setting_file=<path>`)."""
    result, terms = evaluate(runner, cfg, {}, "evaluate")
    atomic_write(out / "evaluate.json", lambda tmp: tmp.write_text(json.dumps(terms, indent=2)))
    atomic_write(out / "evaluate_table2.csv", lambda tmp: result.table.to_csv(tmp, index=False))
    log(f"[calibrate] objective {terms['objective']:.6f} ({int(terms['successes'])} successes vs "
        f"{terms['expected']:.1f}; count {terms['count_term']:.4f}, means {terms['means_term']:.4f}, "
        f"sizes {terms['sizes_term']:.4f})")
    log(markdown_table(result.table.round(2)))
    return terms


def trial_table(trials: list[optuna.trial.FrozenTrial]) -> pd.DataFrame:
    rows = []
    for t in trials:
        row = {"trial": t.number, "objective": t.value, "default": bool(t.user_attrs.get("default", False))}
        row.update({k: v for k, v in t.user_attrs.items() if k not in ("table2", "default")})
        row.update({f"set_{k}": v for k, v in t.params.items()})
        rows.append(row)
    return pd.DataFrame(rows).sort_values("objective").reset_index(drop=True)


def plots(study: optuna.Study, out: Path, log) -> None:
    plt = pyplot()
    from optuna.visualization import matplotlib as ovm

    for name, draw in (("optuna_history.png", ovm.plot_optimization_history),
                       ("optuna_importances.png", ovm.plot_param_importances)):
        try:
            ax = draw(study)
            fig = (ax if not isinstance(ax, np.ndarray) else ax.ravel()[0]).figure
            fig.set_size_inches(9, 6)
            fig.tight_layout()
            atomic_write(out / name, lambda tmp, fig=fig: fig.savefig(tmp, dpi=100, format="png"))
            plt.close(fig)
        except Exception as err:  # too few trials for importances, ...
            log(f"[calibrate] {name} not drawn: {type(err).__name__}: {err}")


def _table2_vs_paper(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    rows = []
    for k in sorted(paper.CLUSTER_MEANS):
        rows.append({"source": "paper", "cluster": k, "size": paper.CLUSTER_SIZES[k],
                     **{p: f"{m:.2f} ({s:.2f})" for p, m, s in zip(PARAMETERS, paper.CLUSTER_MEANS[k],
                                                                   paper.CLUSTER_SDS[k], strict=True)}})
    for source, table in tables.items():
        for _, r in table.iterrows():
            rows.append({"source": source, "cluster": int(r["cluster"]), "size": int(r["size"]),
                         **{p: f"{r[f'{p}_mean']:.2f} ({r[f'{p}_sd']:.2f})" for p in PARAMETERS}})
    return pd.DataFrame(rows)


def _as_table(data: Any) -> pd.DataFrame:
    return data if isinstance(data, pd.DataFrame) else pd.DataFrame(data)


def plausibility(cfg: StudyConfig, params: dict[str, Any]) -> pd.DataFrame:
    """Where each unknown of a setting sits: its value, the default, its range, the share of the range."""
    defaults = default_setting(cfg)
    rows = []
    for name, u in searched(cfg).items():
        value = params.get(name)
        if u.choices is not None:
            where = "-"
            rng = str(list(u.choices))
        else:
            lo, hi = float(u.low), float(u.high)
            x = (math.log(value / lo) / math.log(hi / lo)) if u.log else (value - lo) / (hi - lo)
            where = f"{x:.0%}"
            rng = f"[{lo:g}, {hi:g}]" + (" log" if u.log else "")
        rows.append({"unknown": name, "key": u.key, "best": value, "default": defaults.get(name, "-"),
                     "range": rng, "position in range": where, "reason": u.reason})
    return pd.DataFrame(rows)


def write_report(path: Path, cfg: StudyConfig, trials, best, default, reruns: list[dict], wall: float) -> None:
    c = cfg.calibrate
    b = best[0]
    a = b.user_attrs
    tables = {f"best (trial {b.number})": _as_table(a["table2"])}
    if default is not None:
        tables[f"default (trial {default.number})"] = _as_table(default.user_attrs["table2"])
    within = [f"paper cluster {k}: {'yes' if a[f'paper{k}_within_1p5sd'] else 'no'} (matched to our cluster "
              f"{int(a[f'paper{k}_cluster'])}, distance {a[f'paper{k}_distance_sd']:.2f} SD)"
              for k in sorted(paper.CLUSTER_MEANS)]
    rerun_rows = pd.DataFrame([{k: r[k] for k in ("trial", "engine", "step", "designs", "objective", "successes",
                                                  "expected", "count_ratio", "means_term", "sizes_term", "seconds")}
                               for r in reruns]) if reruns else pd.DataFrame()
    matched = sum(bool(a[f"paper{k}_within_1p5sd"]) for k in paper.CLUSTER_MEANS)
    answer = "yes" if matched == len(paper.CLUSTER_MEANS) else "in part" if matched else "no"
    lines = [
        "# Calibration: the unknowns' setting closest to the paper", "",
        f"**Verdict: does a setting reproduce Table 2 on this grid? {answer.capitalize()}**: the best (trial "
        f"{b.number}) puts {matched} of the paper's {len(paper.CLUSTER_MEANS)} cluster means within 1.5 SD of a "
        f"cluster of ours, with {int(a['successes'])} successes against the paper's {a['expected']:.1f} scaled to "
        f"this grid; objective {b.value:.3f}"
        + (f" against the default setting's {default.value:.3f}" if default is not None else "")
        + " (0 = the paper exactly).", "",
        f"Optuna TPE (seed {c.seed}), {len(trials)} complete trials, engine {cfg.sim.engine}, grid step "
        f"{cfg.grid.step} mm ({int(trials[0].user_attrs['expected'] * 194481 / 658 + 0.5):,} designs) over the "
        f"paper's box; wall time of this run {wall:.0f} s. Objective = {c.w_count} x count + {c.w_means} x means "
        f"+ {c.w_sizes} x sizes (see `pipeline.unknowns.objective`; 0 = the paper exactly).", "",
        f"**Best: trial {b.number}, objective {b.value:.4f}** (count {a['count_term']:.3f}, means "
        f"{a['means_term']:.3f}, sizes {a['sizes_term']:.3f}); default setting: "
        + (f"trial {default.number}, objective {default.value:.4f}." if default else "not in this study."), "",
        f"Count: {int(a['successes'])} successes against the paper's {a['expected']:.1f} scaled to this grid "
        f"(ratio {a['count_ratio']:.2f}).", "",
        "Each paper mean within 1.5 of the paper's SDs (every coordinate) of the matched cluster of ours:", "",
        *[f"- {w}" for w in within], "",
        "## Table 2: paper, best, default (M (SD), mm)", "",
        markdown_table(_table2_vs_paper(tables)), "",
        "## The best setting and how plausible it is", "",
        markdown_table(plausibility(cfg, b.params)), "",
        "Pass it back: copy `best.yaml` to `conf/calibrated/<name>.yaml` and run "
        "`python -m pipeline.calibrate +calibrated=<name> calibrate.evaluate=true` (same grid and engine): it "
        "prints this objective. `best_pipeline.yaml` is the same for `python -m pipeline` (frame folded into the "
        "grid box).", "",
        "## Re-runs of the best trials (finer grid, second engine)", "",
        markdown_table(rerun_rows.round(4)) if len(rerun_rows) else "_(none)_", "",
        "## Best trials", "",
        markdown_table(trial_table(trials).head(10).round(4)), "",
        "![history](optuna_history.png)", "", "![importances](optuna_importances.png)", "",
    ]
    atomic_write(path, lambda tmp: tmp.write_text("\n".join(lines)))
