"""The calibration written out: calibration.md (the verdict, Table 2 beside the paper's, the best setting and
how plausible it is, the re-runs), calibration.json, the trials, best.yaml and Optuna's plots."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
from omegaconf import OmegaConf

from pipeline.atomic import atomic_write
from pipeline.config import StudyConfig
from pipeline.model import paper
from pipeline.model.design import PARAMETERS
from pipeline.outputs.figures.canvas import pyplot
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.calibrate.search import CalibrationResults, Evaluation, default_setting, searched
from pipeline.unknowns import apply, grid_equivalent, setting_yaml


def write_calibration(out: Path, r: CalibrationResults | Evaluation, log=print) -> dict:
    """Every file of a calibration (or of an evaluation) in `out`; returns calibration.json's (evaluate.json's)
    content."""
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(r, Evaluation):
        return _write_evaluation(out, r, log)
    cfg, c, trials, best, default = r.cfg, r.cfg.calibrate, r.trials, r.best, r.default
    table = trial_table(trials)
    atomic_write(out / "calibration_trials.csv", lambda tmp: table.to_csv(tmp, index=False))
    header = (f"Calibrated setting: trial {best[0].number} of study '{c.study_name}', objective "
              f"{best[0].value:.6f}\non grid step {cfg.grid.step} mm, engine {cfg.sim.engine}. Written by "
              "python -m pipeline.calibrate.")
    atomic_write(out / "best.yaml", lambda tmp: tmp.write_text(setting_yaml(cfg, best[0].params, header)))
    atomic_write(out / "best_pipeline.yaml",
                 lambda tmp: tmp.write_text(pipeline_yaml(cfg, best[0].params, header)))
    plots(r.study, out, log)
    wall = r.wall_time_s
    summary = {"trials": len(trials), "best_trial": best[0].number, "best_value": best[0].value,
               "best_params": best[0].params, "best_terms": {k: v for k, v in best[0].user_attrs.items()
                                                            if k != "table2"},
               "default_value": default.value if default else None, "wall_time_s": wall,
               "reruns": [{k: v for k, v in rr.items() if k != "table2"} for rr in r.reruns]}
    atomic_write(out / "calibration.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2, default=str)))
    write_report(out / "calibration.md", cfg, trials, best, default, r.reruns, wall)
    log(f"[calibrate] {out / 'calibration.md'}: best objective {best[0].value:.4f} (trial {best[0].number}), "
        f"default {default.value if default else math.nan:.4f}; {len(trials)} trials, {wall:.1f} s")
    return summary


def _write_evaluation(out: Path, r: Evaluation, log) -> dict:
    """evaluate.json and evaluate_table2.csv: a stored setting's objective, for checking it."""
    terms = r.terms
    atomic_write(out / "evaluate.json", lambda tmp: tmp.write_text(json.dumps(terms, indent=2)))
    atomic_write(out / "evaluate_table2.csv", lambda tmp: r.table2.to_csv(tmp, index=False))
    log(f"[calibrate] objective {terms['objective']:.6f} ({int(terms['successes'])} successes vs "
        f"{terms['expected']:.1f}; count {terms['count_term']:.4f}, means {terms['means_term']:.4f}, "
        f"sizes {terms['sizes_term']:.4f})")
    log(markdown_table(r.table2.round(2)))
    return terms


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
