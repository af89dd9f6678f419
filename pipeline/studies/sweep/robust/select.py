"""Choosing among the sweep's ensembles: which to refine, representatives, distances to the paper's clusters
and how p moves with dt (the ranking itself: `pipeline.ensembles.ranking`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd
from scipy.stats import fisher_exact

from pipeline.config import RobustConfig
from pipeline.ensembles import ensemble as ens
from pipeline.ensembles.factors import dt_factors
from pipeline.ensembles.ranking import best_designs, robust_set
from pipeline.model.design import DESIGN_COLUMNS, PARAMETERS
from pipeline.model.paper import CLUSTER_SDS as PAPER_SDS
from pipeline.studies.sweep.robust.results import RobustResults


def refine_config(rc: RobustConfig, designs: int, workers: int) -> RobustConfig:
    """The refine step's settings: every refined design gets refine_runs runs, the few designs spread
    over the workers."""
    return replace(rc, sequential=False, max_runs=rc.refine_runs, chunk_size=max(1, -(-designs // workers)))


def to_refine(table: pd.DataFrame, rc: RobustConfig) -> pd.DataFrame:
    """The `rc.refine` best designs with a success (a design without one stays at p 0) that hold fewer than
    `rc.refine_runs` runs, by design_id."""
    if not rc.refine or not len(table):
        return table.iloc[:0][DESIGN_COLUMNS]
    top = best_designs(table[table["successes"] > 0], rc.refine)
    return top.loc[top["runs"] < rc.refine_runs, DESIGN_COLUMNS].sort_values("design_id").reset_index(drop=True)


def with_refined(table: pd.DataFrame, refined: pd.DataFrame) -> pd.DataFrame:
    """The table with the refined designs' rows in place of their first ones (members 0..n-1 are the same
    runs as before: results are deterministic), so the designs a report recommends have precise
    estimates, not the few runs that sufficed to decide them (and that selected them)."""
    if not len(refined):
        return table
    rest = table[~table["design_id"].isin(refined["design_id"])]
    return pd.concat([rest, refined], ignore_index=True).sort_values("design_id").reset_index(drop=True)


def refined_so_far(table: pd.DataFrame, rounds: tuple[pd.DataFrame, ...]) -> pd.DataFrame:
    for refined in rounds:
        table = with_refined(table, refined)
    return table


def refine_stage_names(rc: RobustConfig) -> list[str]:
    """Round 1 keeps the stage's old name (and cache); later rounds refine the designs that the refined
    estimates let rise into the best (those estimates fall back from the few runs that selected them)."""
    return ["robust refine", *(f"robust refine {r}" for r in range(2, rc.refine_rounds + 1))]


def radii(tolerance: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Per design of a tolerance table: the certified and the estimated tolerance radius [mm]."""
    rows = []
    for (design_id, label), curve in (tolerance.groupby(["design_id", "label"], sort=False) if len(tolerance)
                                      else []):
        certified, estimated = ens.tolerance_radius(curve.sort_values("rho"), p_min)
        rows.append({"design_id": design_id, "label": label, "radius_certified": certified,
                     "radius_estimated": estimated})
    return pd.DataFrame(rows, columns=["design_id", "label", "radius_certified", "radius_estimated"])


def representatives(table: pd.DataFrame, robust: pd.DataFrame, labels: pd.DataFrame, n: int) -> pd.DataFrame:
    """One design per robust cluster (highest p_low, then p_success, then design_id); with no robust design,
    the n designs of highest p_low instead (label "best_k")."""
    if len(robust):
        data = robust.merge(labels, on="design_id")
        picks = [best_designs(g, 1).iloc[0].assign(label=f"robust_cluster_{c}")
                 for c, g in data.groupby("cluster") if c <= n]
        return pd.DataFrame(picks)[DESIGN_COLUMNS + ["label"]].reset_index(drop=True)
    best = best_designs(table, n)
    return best.assign(label=[f"best_{i + 1}" for i in range(len(best))])[DESIGN_COLUMNS + ["label"]]


def _nearest(mean: np.ndarray, sd: np.ndarray, points: np.ndarray) -> tuple[int | None, float]:
    """Index of the nearest point to `mean` and its distance in units of the paper's SDs (sqrt of the sum
    over the four coordinates of (difference / SD)^2); (None, NaN) without points."""
    if not len(points):
        return None, math.nan
    d = np.sqrt((((points - mean) / sd) ** 2).sum(axis=1))
    i = int(np.argmin(d))
    return i, float(d[i])


def distances_to_paper(stats: pd.DataFrame, table: pd.DataFrame, n_best: int,
                       means: Mapping[int, Sequence[float]]) -> pd.DataFrame:
    """Each paper cluster mean's (`means`: on the robot's links) distance, in paper SDs, to the nearest robust
    cluster mean and to the nearest of the `n_best` designs the report recommends (highest p_low with a
    success): the second still says how far the paper's clusters lie from our best region when no design is
    robust."""
    best = best_designs(table[table["successes"] > 0], n_best)
    ours = stats[[f"{p}_mean" for p in PARAMETERS]].to_numpy() if len(stats) else np.empty((0, 4))
    rows = []
    for k, mean in means.items():
        m, sd = np.array(mean), np.array(PAPER_SDS[k])
        c, d_cluster = _nearest(m, sd, ours)
        b, d_best = _nearest(m, sd, best[list(PARAMETERS)].to_numpy())
        rows.append({"paper_cluster": k,
                     "nearest_robust_cluster": None if c is None else int(stats.iloc[c]["cluster"]),
                     "distance_sd": d_cluster,
                     "nearest_best_design": None if b is None else int(best.iloc[b]["design_id"]),
                     "best_p_success": math.nan if b is None else float(best.iloc[b]["p_success"]),
                     "distance_sd_best": d_best})
    return pd.DataFrame(rows)


def dt_comparison(table: pd.DataFrame, rc: RobustConfig, dt: float) -> pd.DataFrame:
    """How p moves with dt, from the ensemble's own runs: per dt level, the runs and successes over all
    designs and over the refined ones (rc.refine_runs runs each), and how many refined designs' p at
    that level differs from the first level's (two-sided Fisher exact test at 5 %)."""
    factors = dt_factors(rc)
    if len(factors) < 2 or not len(table):
        return pd.DataFrame()
    refined = table[table["runs"] >= rc.refine_runs]
    first = factors[0]
    rows = []
    for f in factors:
        differ = sum(
            fisher_exact([[r[f"successes_dt{f}"], r[f"runs_dt{f}"] - r[f"successes_dt{f}"]],
                          [r[f"successes_dt{first}"], r[f"runs_dt{first}"] - r[f"successes_dt{first}"]]]).pvalue < 0.05
            for _, r in refined.iterrows()) if f != first else 0
        k, n = int(table[f"successes_dt{f}"].sum()), int(table[f"runs_dt{f}"].sum())
        kr, nr = int(refined[f"successes_dt{f}"].sum()), int(refined[f"runs_dt{f}"].sum())
        rows.append({"dt_ms": dt / f * 1e3, "factor": f, "runs": n, "successes": k, "p_all": k / n if n else math.nan,
                     "refined_runs": nr, "refined_successes": kr, "p_refined": kr / nr if nr else math.nan,
                     "refined_differ_from_first": differ, "refined": len(refined)})
    return pd.DataFrame(rows)


def headline(r: RobustResults, designs: int, threshold: float) -> str:
    """The log's line on the robust stages."""
    rc = r.rc
    return (f"[robust] {r.entered:,} of {designs:,} designs entered the ensemble (screened out: nominal "
            f"{', '.join(ens.SKIP)}, or height outside {threshold - rc.screen_below:g}-{threshold + rc.screen_above:g} "
            f"mm), {int(r.table['runs'].sum()):,} runs; {len(robust_set(r.table, rc.p_min)):,} robust designs (95 % "
            f"interval above p_min {rc.p_min:g})")


def stage_time(timings: dict[str, float]) -> float:
    """The ensemble's cost [s]: its chunked stages (ensembles and every refine round), as compared with
    `simulate`."""
    return timings.get("robust", math.nan) + sum(t for name, t in timings.items()
                                                 if name.startswith("robust refine"))
