"""The same designs in every engine and timestep, and what survives a change of engine.

Each engine runs with its own `conf/sim/<engine>.yaml` (only dt is set from `compare.dts`), through the
same cached, chunked simulate stage as the sweep. `run_compare` writes `engines.md`, `engines.csv`,
`engines_paper_means.csv` and the disagreement plots into a run directory.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from pipeline.cli import CONF_DIR  # noqa: E402
from pipeline.config import (  # noqa: E402
    DesignConfig,
    JumpConfig,
    PipelineConfig,
    SimConfig,
    jump_slice,  # noqa: E402
)
from pipeline.model import paper  # noqa: E402
from pipeline.model.design import make_grid  # noqa: E402
from pipeline.sim.engine import EngineUnavailable  # noqa: E402
from pipeline.sim.jumper import Jumper  # noqa: E402
from pipeline.sim.outcome import DEGENERATE, SUCCESS  # noqa: E402
from pipeline.study.cache import atomic_write  # noqa: E402
from pipeline.study.markdown import markdown_table  # noqa: E402
from pipeline.study.runner import Runner  # noqa: E402
from pipeline.study.stages.simulate import simulate  # noqa: E402
from pipeline.study.stages.stability import jaccard  # noqa: E402
from pipeline.study.versions import run_versions, versions_line  # noqa: E402


def engine_sim(engine: str, dt: float) -> SimConfig:
    """`conf/sim/<engine>.yaml` on the typed schema, with dt replaced."""
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), OmegaConf.load(Path(CONF_DIR) / "sim" / f"{engine}.yaml"))
    return replace(OmegaConf.to_object(merged), dt=dt)


def paper_means_in_engines(cfg: JumpConfig, engines: list[str], dts: list[float]) -> pd.DataFrame:
    """The paper's four Table 2 cluster means simulated in every engine at every dt (each engine with its own
    `conf/sim/<engine>.yaml`); an engine that cannot be loaded here is listed as unavailable."""
    rows = []
    for engine, dt in itertools.product(engines, dts):
        try:
            jumper = Jumper(replace(cfg, sim=engine_sim(engine, dt)))
        except EngineUnavailable as err:
            rows.append({"engine": engine, "dt_ms": dt * 1e3, "paper cluster": 0, "category": f"unavailable: {err}"})
            continue
        try:
            for k, mean in paper.CLUSTER_MEANS.items():
                o = jumper.run(DesignConfig(*mean))[0]
                rows.append({"engine": engine, "dt_ms": dt * 1e3, "paper cluster": k, "category": o.category,
                             "height_mm": o.height, "t_liftoff_ms": o.t_liftoff * 1e3,
                             "energy_excess_mJ": o.energy_excess * 1e3})
        finally:
            jumper.close()
    return pd.DataFrame(rows)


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


def disagreement_plot(path: Path, tables: dict, reference: str, dt: float) -> None:
    others = [e for (e, d) in tables if d == dt and e != reference]
    fig, axes = plt.subplots(len(others), 2, figsize=(11, 4.5 * len(others)), squeeze=False)
    base = tables[(reference, dt)]
    for row, other in enumerate(others):
        m = base.merge(tables[(other, dt)], on="design_id", suffixes=("", "_o"))
        differ = m[m["category"] != m["category_o"]]
        for ax, (x, y) in zip(axes[row], [("x_h", "y_h"), ("x_k", "y_k")], strict=True):
            counts = differ.groupby([x, y]).size().reset_index(name="n")
            sc = ax.scatter(counts[x], counts[y], c=counts["n"], s=25, cmap="magma_r")
            fig.colorbar(sc, ax=ax, label="designs whose outcome differs")
            ax.set(xlabel=f"{x} [mm]", ylabel=f"{y} [mm]", title=f"{reference} vs {other}, dt {dt * 1e3:g} ms")
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=100, bbox_inches="tight", format="png"))
    plt.close(fig)


def run_compare(cfg: PipelineConfig, out: Path, log=print) -> pd.DataFrame:
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    designs = make_grid(cfg.grid)
    threshold = cfg.outcome.height_threshold
    tables = {}
    for engine, dt in itertools.product(cfg.compare.engines, cfg.compare.dts):
        jcfg = replace(jump_slice(cfg), sim=engine_sim(str(engine), dt))
        tables[(str(engine), dt)] = simulate(runner, f"{engine} dt={dt * 1e3:g} ms", jcfg, designs)
    means_table = paper_means_in_engines(jump_slice(cfg), [str(e) for e in cfg.compare.engines], cfg.compare.dts)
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
