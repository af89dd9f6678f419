"""Stage: how the outcome moves when the timestep shrinks (successes + as many random failures)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.config import GridConfig, StabilityConfig
from pipeline.model.design import PARAMETERS
from pipeline.runs.filter import jaccard, sample_failures
from pipeline.sim.outcome import DEGENERATE, SUCCESS


def neighbours(designs: pd.DataFrame, of: pd.DataFrame, bounds: dict[str, list[float]], step: float,
               reach: int) -> pd.DataFrame:
    """Designs of the grid within `reach` steps (in every parameter) of the designs `of`."""
    if reach <= 0 or of.empty:
        return designs.iloc[:0]
    index = {p: np.rint((designs[p].to_numpy() - bounds[p][0]) / step).astype(int) for p in PARAMETERS}
    wanted = set()
    centres = np.column_stack([np.rint((of[p].to_numpy() - bounds[p][0]) / step).astype(int) for p in PARAMETERS])
    offsets = np.array(np.meshgrid(*[np.arange(-reach, reach + 1)] * 4, indexing="ij")).reshape(4, -1).T
    for centre in centres:
        wanted.update(map(tuple, centre + offsets))
    keys = list(zip(*(index[p] for p in PARAMETERS), strict=True))
    return designs[[k in wanted for k in keys]]


def compare(base: pd.DataFrame, finer: pd.DataFrame, threshold: float, factor: int) -> dict:
    """Outcome changes between the base run and the same designs at dt / factor."""
    merged = base.merge(finer, on="design_id", suffixes=("", "_fine"))
    ok, ok_fine = merged["category"] == SUCCESS, merged["category_fine"] == SUCCESS
    high, high_fine = merged["height"] > threshold, merged["height_fine"] > threshold
    ids = merged["design_id"].to_numpy()
    dh = (merged["height_fine"] - merged["height"]).dropna()
    base_ids, fine_ids = set(ids[ok]), set(ids[ok_fine])
    return {
        "factor": factor,
        "designs": len(merged),
        "outcome_changed": float((merged["category"] != merged["category_fine"]).mean()) if len(merged) else np.nan,
        "successes_base": int(ok.sum()),
        "successes_fine": int(ok_fine.sum()),
        "lost": len(base_ids - fine_ids),
        "gained": len(fine_ids - base_ids),
        "jaccard_success": jaccard(set(ids[ok]), set(ids[ok_fine])),
        "jaccard_height": jaccard(set(ids[high]), set(ids[high_fine])),
        "height_change_median_mm": float(dh.median()) if len(dh) else np.nan,
        "height_change_abs_p95_mm": float(dh.abs().quantile(0.95)) if len(dh) else np.nan,
    }


def sample(cfg: StabilityConfig, grid: GridConfig, outcomes: pd.DataFrame, solutions: pd.DataFrame) -> pd.DataFrame:
    """The designs re-simulated at smaller timesteps: every success (up to `max_designs`), as many random
    failures, and the successes' grid neighbours (where designs that become successes appear)."""
    picked = solutions.iloc[: cfg.max_designs]
    bounds = {p: list(getattr(grid, p)) for p in PARAMETERS}
    around = neighbours(outcomes, picked, bounds, grid.step, cfg.neighbourhood)
    around = around[around["category"] != DEGENERATE]
    return pd.concat([picked, sample_failures(outcomes, len(picked), cfg.seed), around],
                     ignore_index=True).drop_duplicates("design_id").sort_values("design_id")


def summarise(base: pd.DataFrame, threshold: float, factors: list[int], *finer: pd.DataFrame) -> pd.DataFrame:
    """One `compare` row per factor, for the re-simulated tables in the same order (none for no sample)."""
    if base.empty:
        return pd.DataFrame()
    return pd.DataFrame([compare(base, table, threshold, f) for f, table in zip(factors, finer, strict=True)])
