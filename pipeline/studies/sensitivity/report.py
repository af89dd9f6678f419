"""The screening written out: sensitivity.md (the verdict, the ranking, the ranges, the effects, the sweeps)
and its declared files (`outputs`)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from pipeline.atomic import atomic_write
from pipeline.outputs.declared import Output, in_section, write_outputs
from pipeline.outputs.markdown import markdown_table
from pipeline.studies.sensitivity.outputs import EFFECTS, OUTPUTS, SWEEPS, summary
from pipeline.studies.sensitivity.study import SensitivityResults
from pipeline.unknowns import METRICS, active_unknowns


def write_sensitivity(out: Path, r: SensitivityResults, log=print) -> dict:
    """sensitivity.md and its declared files in `out`; returns sensitivity.json's content."""
    out.mkdir(parents=True, exist_ok=True)
    written = write_outputs(out, OUTPUTS, r)
    write_report(out / "sensitivity.md", r, written)
    log(f"[sensitivity] {out / 'sensitivity.md'} ({r.wall_time_s:.1f} s)")
    return summary(r)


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


def write_report(path: Path, r: SensitivityResults, written: list[Output]) -> None:
    cfg, results, table, rank, wall = r.cfg, r.runs, r.table, r.rank, r.wall_time_s
    unknowns = active_unknowns(cfg)

    def cited(section: str) -> str:
        return ", ".join(o.cited() for o in in_section(written, section) if not o.name.endswith(".png"))

    def images(section: str) -> list[str]:
        return [o.image() for o in in_section(written, section) if o.name.endswith(".png")]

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
        f"Table: {cited(EFFECTS)}.", "", *images(EFFECTS), "",
        "## The sweeps", "",
        f"Successes per sweep: min {results['successes'].min():.0f}, median {results['successes'].median():.0f}, "
        f"max {results['successes'].max():.0f}; mean height {results['mean_height'].min():.1f}-"
        f"{results['mean_height'].max():.1f} mm; falls {results['fall_share'].min():.1%}-"
        f"{results['fall_share'].max():.1%}. Every sweep, and the summary: {cited(SWEEPS)}.", "",
    ]
    atomic_write(path, lambda tmp: tmp.write_text("\n".join(lines)))
