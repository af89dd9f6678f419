"""The same designs in every engine and timestep, and what survives a change of engine.

Each engine runs with its own settings (`conf/sim/<engine>.yaml`, composed by the entry point; only dt is
set from `compare.dts`), through the same cached, chunked simulate stage as the sweep. `run_compare` writes
`engines.md`, `engines.csv`, `engines_paper_means.csv` and the disagreement plots into a run directory.
"""

from __future__ import annotations

import itertools
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.atomic import atomic_write
from pipeline.config import PipelineConfig
from pipeline.execution.runner import Runner
from pipeline.execution.versions import run_versions, versions_line
from pipeline.model.design import make_grid
from pipeline.outputs.markdown import markdown_table
from pipeline.runs.engines import paper_means_in_engines
from pipeline.runs.filter import jaccard
from pipeline.runs.simulate import simulate
from pipeline.sim.outcome import DEGENERATE, SUCCESS
from pipeline.sim.spec import RunSpec
from pipeline.studies.compare.figures import disagreement_plot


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




def run_compare(cfg: PipelineConfig, engine_specs: dict[str, RunSpec], out: Path, log=print) -> pd.DataFrame:
    """The grid in every engine of `engine_specs` (each with its own settings) at every `compare.dts`;
    writes engines.md, engines.csv, engines_paper_means.csv and the disagreement figures into `out`."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    designs = make_grid(cfg.grid)
    threshold = cfg.outcome.height_threshold
    tables = {}
    for (engine, spec), dt in itertools.product(engine_specs.items(), cfg.compare.dts):
        tables[(engine, dt)] = simulate(runner, f"{engine} dt={dt * 1e3:g} ms", spec.with_dt(dt), designs)
    means_table = pd.concat([paper_means_in_engines({e: s.with_dt(dt) for e, s in engine_specs.items()})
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
    atomic_write(out / "engines.csv", lambda tmp: pairs_all.to_csv(tmp, index=False))
    atomic_write(out / "engines_paper_means.csv", lambda tmp: means_table.to_csv(tmp, index=False))
    reference = str(cfg.compare.engines[0])
    for dt in cfg.compare.dts:
        disagreement_plot(out / f"disagreement_dt{dt * 1e3:g}ms.png", tables, reference, dt)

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
    verdicts = "\n".join(f"| {c} | {'yes' if every else 'no'} | {'yes' if some else 'no'} |"
                         for c, every, some in conclusions)
    text = f"""# Engines compared

Grid: {len(designs):,} designs (step {cfg.grid.step:g} mm); engines {", ".join(map(str, cfg.compare.engines))};
timesteps {", ".join(f"{d * 1e3:g} ms" for d in cfg.compare.dts)}. Wall time {time.perf_counter() - start:.0f} s.
Software: {versions_line(run_versions())}.

## Outcome counts

{markdown_table(counts, ".0f")}

## Pairs of engines (same dt) and of timesteps (same engine)

{markdown_table(pairs_all, ".3f")}

## The paper's Table 2 cluster means in every engine

{markdown_table(means_table, ".1f")}

## Which conclusions hold in every engine

| conclusion | in every engine (pair) and dt | in at least one |
|---|---|---|
{verdicts}

Where the outcomes disagree (reference engine {reference}):
""" + "\n".join(f"\n![dt {d * 1e3:g} ms](disagreement_dt{d * 1e3:g}ms.png)" for d in cfg.compare.dts) + "\n"
    atomic_write(out / "engines.md", lambda tmp: tmp.write_text(text))
    log(f"[compare] {out / 'engines.md'}")
    return pairs
