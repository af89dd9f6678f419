"""The screening written out: sensitivity.md (the verdict, the ranking, the ranges, the effects, the sweeps),
its tables and the effects figure."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from pipeline.atomic import atomic_write
from pipeline.config import StudyConfig
from pipeline.outputs.figures.canvas import save
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.sensitivity.study import SensitivityResults
from pipeline.unknowns import METRICS, active_unknowns


def write_sensitivity(out: Path, r: SensitivityResults, log=print) -> dict:
    """sensitivity.md, .csv, .json, sensitivity_runs.csv and effects.png in `out`; returns the json's content."""
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "sensitivity_runs.csv", lambda tmp: r.runs.to_csv(tmp, index=False))
    atomic_write(out / "sensitivity.csv", lambda tmp: r.table.to_csv(tmp, index=False))
    plot_effects(out / "effects.png", r.table)
    write_report(out / "sensitivity.md", r.cfg, r.runs, r.table, r.rank, r.wall_time_s)
    summary = {"sweeps": len(r.runs), "unknowns": list(active_unknowns(r.cfg)),
               "designs_per_sweep": r.designs_per_sweep, "wall_time_s": r.wall_time_s,
               "ranking": r.rank["unknown"].tolist()}
    atomic_write(out / "sensitivity.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2)))
    log(f"[sensitivity] {out / 'sensitivity.md'} ({r.wall_time_s:.1f} s)")
    return summary


def plot_effects(path: Path, table: pd.DataFrame) -> Path:
    """mu* against sigma per output (Morris's plane), and a bar chart of mu* per unknown."""
    outputs = list(METRICS)
    fig = Figure(figsize=(18, 8))
    axes = fig.subplots(2, 4)
    for ax, metric in zip(axes.ravel(), outputs, strict=False):
        sub = table[table["output"] == metric].sort_values("mu_star")
        ax.barh(sub["unknown"], sub["mu_star"], xerr=sub["sigma"].fillna(0), color="tab:blue", alpha=0.7)
        ax.set_title(f"{metric}: mu* (bar) +- sigma")
        ax.tick_params(axis="y", labelsize=7)
    ax = axes.ravel()[-1]
    sub = table[table["output"] == "mean_height"]
    ax.scatter(sub["mu_star"], sub["sigma"])
    for _, r in sub.iterrows():
        ax.annotate(r["unknown"], (r["mu_star"], r["sigma"]), fontsize=7)
    ax.set_xlabel("mu* [mm]")
    ax.set_ylabel("sigma [mm]")
    ax.set_title("mean_height: Morris plane")
    fig.tight_layout()
    save(fig, path, dpi=100)
    return path


def verdict(rank: pd.DataFrame, results: pd.DataFrame) -> str:
    """The screening's answer in one paragraph: the unknowns that move the outputs most, those that move none."""
    def named(rows: pd.DataFrame) -> str:
        return ", ".join(f"{r.unknown} ({r.mean_rank:.1f})" for r in rows.itertuples(index=False))

    still = rank.loc[rank[list(METRICS)].fillna(0).eq(0).all(axis=1), "unknown"].tolist()
    most = min(3, len(rank))
    text = (f"**Verdict: {named(rank.head(most))} decide the result most** (mean rank of mu* over the "
            f"{len(METRICS)} outputs; {len(rank)} unknowns screened).")
    text += (f" No effect at all on any output: {', '.join(still)}." if still else "")
    if results["successes"].max() == 0:
        text += " No sweep has a success: the ranking rests on heights and falls, not on the success count or region."
    return text


def write_report(path: Path, cfg: StudyConfig, results: pd.DataFrame, table: pd.DataFrame, rank: pd.DataFrame,
                 wall: float) -> None:
    unknowns = active_unknowns(cfg)
    lines = [
        "# Which unknowns decide the result: Morris screening", "",
        verdict(rank, results), "",
        f"Engine {cfg.sim.engine}, grid step {cfg.grid.step} mm over the box x_h {list(cfg.grid.x_h)}, y_h "
        f"{list(cfg.grid.y_h)}, x_k {list(cfg.grid.x_k)}, y_k {list(cfg.grid.y_k)} "
        f"({int(results['successes'].count())} sweeps of {len(unknowns)} unknowns, r = "
        f"{cfg.sensitivity.trajectories}, {cfg.sensitivity.levels} levels, seed {cfg.sensitivity.seed}; "
        f"wall time {wall:.0f} s).", "",
        "mu* = mean |elementary effect| of moving the unknown across its whole plausible range (unit range; "
        "categorical: equal bins), in the output's units (successes: designs; centroid, height: mm; falls: share). "
        "sigma large against mu*: the effect depends on the other unknowns (interaction) or is non-linear. "
        "Centroids are undefined for a sweep without successes: their effects use the pairs where both ends "
        "have successes (`n_effects`).", "",
        "## Ranking (mean rank of mu* over the seven outputs)", "",
        markdown_table(rank.round(4)), "",
        "## Ranges (conf/unknowns)", "",
        markdown_table(pd.DataFrame([{"unknown": n, "key": u.key,
                                      "range": str(list(u.choices)) if u.choices is not None else
                                      f"[{u.low}, {u.high}]" + (" log" if u.log else ""),
                                      "reason": u.reason} for n, u in unknowns.items()])), "",
        "## Effects per output", "",
        markdown_table(table.round(4)), "",
        "## The sweeps", "",
        f"Successes per sweep: min {results['successes'].min():.0f}, median {results['successes'].median():.0f}, "
        f"max {results['successes'].max():.0f}; mean height {results['mean_height'].min():.1f}-"
        f"{results['mean_height'].max():.1f} mm; falls {results['fall_share'].min():.1%}-"
        f"{results['fall_share'].max():.1%}. Every sweep: `sensitivity_runs.csv`.", "",
        "![effects](effects.png)", "",
    ]
    atomic_write(path, lambda tmp: tmp.write_text("\n".join(lines)))
