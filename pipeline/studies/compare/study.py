"""The same designs in every engine and timestep, and what survives a change of engine.

Each engine runs with its own settings (`conf/sim/<engine>.yaml`; only dt is set from `compare.dts`), through
the same cached, chunked simulate stage as the sweep. `run_compare` computes, `report.write_compare` writes
`engines.md` and its declared tables and figures (`outputs`) into a run directory.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd

from pipeline.config import PipelineConfig
from pipeline.execution.runner import Runner
from pipeline.execution.versions import run_versions
from pipeline.model.design import make_grid
from pipeline.runs.engines import paper_means_in_engines
from pipeline.runs.filter import jaccard
from pipeline.runs.simulate import simulate
from pipeline.sim.engine_specs import engine_specs as specs_in
from pipeline.sim.outcome import DEGENERATE, SUCCESS
from pipeline.sim.spec import RunSpec


def pair_metrics(a: pd.DataFrame, b: pd.DataFrame, threshold: float) -> dict:
    m = a.merge(b, on="design_id", suffixes=("_a", "_b"))
    m = m[m["category_a"] != DEGENERATE]
    ids = m["design_id"].to_numpy()
    ok_a, ok_b = m["category_a"] == SUCCESS, m["category_b"] == SUCCESS
    hi_a, hi_b = m["height_a"] > threshold, m["height_b"] > threshold
    heights = m[["height_a", "height_b"]].dropna()
    return {
        "designs": len(m),
        "outcome_agrees": float((m["category_a"] == m["category_b"]).mean()),
        "height_correlation": float(heights.corr().iloc[0, 1]) if len(heights) > 2 else np.nan,
        "height_median_diff_mm": float((heights["height_b"] - heights["height_a"]).median()),
        "jaccard_height_gt_threshold": jaccard(set(ids[hi_a]), set(ids[hi_b])),
        "jaccard_success": jaccard(set(ids[ok_a]), set(ids[ok_b])),
        "successes_a": int(ok_a.sum()), "successes_b": int(ok_b.sum()),
    }


@dataclass(frozen=True)
class CompareResults:
    """The grid in every engine and timestep, and how far the runs agree."""

    cfg: PipelineConfig
    designs: int  # designs in the grid
    tables: dict[tuple[str, float], pd.DataFrame]  # the outcome table per (engine, dt)
    paper_means: pd.DataFrame  # the paper's cluster means in every engine at every dt
    pairs: pd.DataFrame  # `pair_metrics` of every two engines at one dt
    pairs_all: pd.DataFrame  # those, then every two timesteps of one engine
    counts: pd.DataFrame  # outcome counts per (engine, dt)
    conclusions: list[tuple[str, bool, bool]]  # (conclusion, holds in every run, holds in one at least)
    elapsed_s: float
    versions: dict[str, str]


def run_compare(cfg: PipelineConfig, engine_specs: dict[str, RunSpec] | None = None, log=print) -> CompareResults:
    """The grid in every engine of `engine_specs` (default: each of `compare.engines` with its own settings) at
    every `compare.dts`."""
    start = time.perf_counter()
    specs = specs_in(cfg, cfg.compare.engines) if engine_specs is None else engine_specs
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    designs = make_grid(cfg.grid)
    threshold = cfg.outcome.height_threshold
    tables = {}
    for (engine, spec), dt in itertools.product(specs.items(), cfg.compare.dts):
        tables[(engine, dt)] = simulate(runner, f"{engine} dt={dt * 1e3:g} ms", spec.with_dt(dt), designs)
    means_table = pd.concat([paper_means_in_engines({e: s.with_dt(dt) for e, s in specs.items()})
                             for dt in cfg.compare.dts], ignore_index=True)
    rows = []
    for dt in cfg.compare.dts:
        for a, b in itertools.combinations([str(e) for e in cfg.compare.engines], 2):
            rows.append({"dt_ms": dt * 1e3, "engine_a": a, "engine_b": b,
                         **pair_metrics(tables[(a, dt)], tables[(b, dt)], threshold)})
    pairs = pd.DataFrame(rows)
    for engine in cfg.compare.engines:
        for d1, d2 in itertools.combinations(cfg.compare.dts, 2):
            rows.append({"dt_ms": f"{d1 * 1e3:g} vs {d2 * 1e3:g}", "engine_a": str(engine), "engine_b": str(engine),
                         **pair_metrics(tables[(str(engine), d1)], tables[(str(engine), d2)], threshold)})
    pairs_all = pd.DataFrame(rows)
    counts = pd.DataFrame([{"engine": e, "dt_ms": f"{d * 1e3:g}", **t["category"].value_counts().to_dict()}
                           for (e, d), t in tables.items()]).fillna(0)
    all_fail = means_table.groupby(["engine", "dt_ms"])["category"].apply(lambda c: (c != SUCCESS).all())
    succ = counts[SUCCESS] if SUCCESS in counts else pd.Series(0, index=counts.index)
    same_dt = pairs_all[pairs_all["engine_a"] != pairs_all["engine_b"]]
    conclusions = [
        ("none of the paper's four cluster means is a success", bool(all_fail.all()), bool(all_fail.any())),
        ("the grid has at least one success", bool((succ > 0).all()), bool((succ > 0).any())),
        ("jump heights agree across engines (correlation >= 0.9)",
         bool((same_dt["height_correlation"] >= 0.9).all()), bool((same_dt["height_correlation"] >= 0.9).any())),
        ("the success sets agree across engines (Jaccard >= 0.5)",
         bool((same_dt["jaccard_success"] >= 0.5).all()), bool((same_dt["jaccard_success"] >= 0.5).any())),
    ]
    return CompareResults(cfg, len(designs), tables, means_table, pairs, pairs_all, counts, conclusions,
                          time.perf_counter() - start, run_versions())
