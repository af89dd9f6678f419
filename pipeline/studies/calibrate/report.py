"""The calibration written out: calibration.md (the verdict, Table 2 beside the paper's, the best setting and
how plausible it is, the re-runs) and its declared files (`outputs`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.atomic import atomic_write
from pipeline.config import StudyConfig
from pipeline.model import paper
from pipeline.model.design import PARAMETERS
from pipeline.outputs.declared import Output, in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.calibrate.outputs import (
    EVALUATION,
    OUTPUTS,
    PLOTS,
    SETTING,
    TRIALS,
    summary,
    terms_of,
    trial_table,
)
from pipeline.studies.calibrate.search import CalibrationResults, Evaluation, default_setting, searched


def write_calibration(out: Path, r: CalibrationResults | Evaluation, log=print) -> dict:
    """Every file of a calibration (or of an evaluation) in `out`; returns calibration.json's (evaluate.json's)
    content."""
    out.mkdir(parents=True, exist_ok=True)
    if isinstance(r, Evaluation):
        write_outputs(out, EVALUATION, r, log)
        t = r.terms
        log(f"[calibrate] objective {t.objective:.6f} ({t.successes} successes vs {t.expected:.1f}; count "
            f"{t.count_term:.4f}, means {t.means_term:.4f}, sizes {t.sizes_term:.4f})")
        log(markdown_table(r.table2.round(2)))
        return t.attrs()
    written = write_outputs(out, OUTPUTS, r, lambda line: log(f"[calibrate] {line}"))
    write_report(out / "calibration.md", r, written)
    best, default = r.best[0], r.default
    log(f"[calibrate] {out / 'calibration.md'}: best objective {best.value:.4f} (trial {best.number}), "
        f"default {default.value if default else math.nan:.4f}; {len(r.trials)} trials, {r.wall_time_s:.1f} s")
    return summary(r)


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


def write_report(path: Path, r: CalibrationResults, written: list[Output]) -> None:
    cfg, trials, default, wall = r.cfg, r.trials, r.default, r.wall_time_s
    c = cfg.calibrate
    b = r.best[0]
    a = terms_of(b)
    tables = {f"best (trial {b.number})": _as_table(b.user_attrs["table2"])}
    if default is not None:
        tables[f"default (trial {default.number})"] = _as_table(default.user_attrs["table2"])
    within = [f"paper cluster {k}: {'yes' if m.within_1p5sd else 'no'} (matched to our cluster {m.cluster}, "
              f"distance {m.distance_sd:.2f} SD)" for k, m in a.matches.items()]
    shown = ("trial", "engine", "step", "designs", "objective", "successes", "expected", "count_ratio", "means_term",
             "sizes_term", "seconds")
    rerun_rows = pd.DataFrame([{k: rr.row()[k] for k in shown} for rr in r.reruns]) if r.reruns else pd.DataFrame()
    matched = a.matched()
    answer = "yes" if matched == len(paper.CLUSTER_MEANS) else "in part" if matched else "no"

    def cited(section: str) -> str:
        return ", ".join(o.cited() for o in in_section(written, section))

    lines = [
        "# Calibration: the unknowns' setting closest to the paper", "",
        f"**Verdict: does a setting reproduce Table 2 on this grid? {answer.capitalize()}**: the best (trial "
        f"{b.number}) puts {matched} of the paper's {len(paper.CLUSTER_MEANS)} cluster means within 1.5 SD of a "
        f"cluster of ours, with {a.successes} successes against the paper's {a.expected:.1f} scaled to "
        f"this grid; objective {b.value:.3f}"
        + (f" against the default setting's {default.value:.3f}" if default is not None else "")
        + " (0 = the paper exactly).", "",
        f"Optuna TPE (seed {c.seed}), {len(trials)} complete trials, engine {cfg.sim.engine}, grid step "
        f"{cfg.grid.step} mm ({int(terms_of(trials[0]).expected * 194481 / 658 + 0.5):,} designs) over the "
        f"paper's box; wall time of this run {wall:.0f} s. Objective = {c.w_count} x count + {c.w_means} x means "
        f"+ {c.w_sizes} x sizes (see `pipeline.unknowns.objective`; 0 = the paper exactly).", "",
        f"**Best: trial {b.number}, objective {b.value:.4f}** (count {a.count_term:.3f}, means "
        f"{a.means_term:.3f}, sizes {a.sizes_term:.3f}); default setting: "
        + (f"trial {default.number}, objective {default.value:.4f}." if default else "not in this study."), "",
        f"Count: {a.successes} successes against the paper's {a.expected:.1f} scaled to this grid "
        f"(ratio {a.count_ratio:.2f}).", "",
        "Each paper mean within 1.5 of the paper's SDs (every coordinate) of the matched cluster of ours:", "",
        *[f"- {w}" for w in within], "",
        "## Table 2: paper, best, default (M (SD), mm)", "",
        markdown_table(_table2_vs_paper(tables)), "",
        "## The best setting and how plausible it is", "",
        markdown_table(plausibility(cfg, b.params)), "",
        f"Files: {cited(SETTING)}. Pass it back: copy `best.yaml` to `conf/calibrated/<name>.yaml` and run "
        "`python -m pipeline.calibrate +calibrated=<name> calibrate.evaluate=true` (same grid and engine): it "
        "prints this objective. `best_pipeline.yaml` is the same for `python -m pipeline` (frame folded into the "
        "grid box).", "",
        "## Re-runs of the best trials (finer grid, second engine)", "",
        markdown_table(rerun_rows.round(4)) if len(rerun_rows) else "_(none)_", "",
        "## Best trials", "",
        markdown_table(trial_table(trials).head(10).round(4)), "",
        f"Every trial, and the summary: {cited(TRIALS)}.", "",
        *(line for o in in_section(written, PLOTS) for line in (o.image(), "")),
    ]
    atomic_write(path, lambda tmp: tmp.write_text("\n".join(lines)))
