"""The whole study as one DAG: grid -> simulate -> filter -> cluster -> analytic -> stability -> report."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.config import PipelineConfig, jump_slice
from pipeline.model.design import PARAMETERS, make_grid
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.sim.outcome import DEGENERATE
from pipeline.sim.spec import run_spec
from pipeline.study.cache import atomic_write
from pipeline.study.engines import paper_means_in_engines
from pipeline.study.replay import write_overview_recording
from pipeline.study.report import write_report
from pipeline.study.runner import Runner, sample_failures
from pipeline.study.stages import recordings
from pipeline.study.stages.analytic import analyse, com_offset_from_toe, loci
from pipeline.study.stages.cluster import cluster, table2
from pipeline.study.stages.filter import successes
from pipeline.study.stages.stability import compare, neighbours

DESIGN_COLUMNS = ["design_id", *PARAMETERS]
STABILITY_CHUNK = 25  # small chunks: the few hundred re-simulated designs spread over every worker


def write_table(out: Path, name: str, table: pd.DataFrame, csv: bool = True) -> None:
    atomic_write(out / f"{name}.parquet", lambda tmp: table.to_parquet(tmp, index=False, compression="zstd"))
    if csv:
        atomic_write(out / f"{name}.csv", lambda tmp: table.to_csv(tmp, index=False))


def run_study(cfg: PipelineConfig, out: Path, log=print) -> dict:
    """Run (or reuse) every stage and write tables, plots and report.md into `out`."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    threshold = cfg.outcome.height_threshold

    designs = runner.stage("grid", make_grid, cfg.grid)
    log(f"[grid] {len(designs):,} designs")
    outcomes = runner.simulate("simulate", jump_slice(cfg), designs)
    solutions = runner.stage("filter", successes, outcomes, threshold)
    log(f"[filter] {len(solutions):,} successes")
    labels = runner.stage("cluster", cluster, cfg.cluster, solutions)
    stats = table2(solutions, labels, cfg.cluster.n_report)

    spec = run_spec(jump_slice(cfg))
    robot = spec.robot
    contrast = sample_failures(outcomes, cfg.analytic.failure_sample, cfg.analytic.seed)
    analysed = runner.stage("analytic", analyse, spec,
                            pd.concat([solutions[DESIGN_COLUMNS], contrast[DESIGN_COLUMNS]], ignore_index=True))
    analysed["success"] = analysed["design_id"].isin(solutions["design_id"])
    cluster_k = analysed.merge(labels, on="design_id").groupby("cluster")["K"].mean()
    cluster_loci = {}
    for label, k in cluster_k.items():
        if label <= cfg.cluster.n_report and np.isfinite(k):
            row = stats[stats["cluster"] == label].iloc[0]
            cluster_loci[int(label)] = loci(spec, float(k), (row["x_k_mean"], row["y_k_mean"]))

    stable = []
    picked = solutions.iloc[: cfg.stability.max_designs]
    bounds = {p: list(getattr(cfg.grid, p)) for p in PARAMETERS}
    around = neighbours(outcomes, picked, bounds, cfg.grid.step, cfg.stability.neighbourhood)
    around = around[around["category"] != DEGENERATE]
    sample = pd.concat([picked, sample_failures(outcomes, len(picked), cfg.stability.seed), around],
                       ignore_index=True).drop_duplicates("design_id").sort_values("design_id")
    if len(sample):
        for factor in cfg.stability.factors:
            finer = runner.simulate(f"stability dt/{factor}", jump_slice(cfg, cfg.sim.dt / factor),
                                    sample[DESIGN_COLUMNS], chunk_size=STABILITY_CHUNK)
            stable.append(compare(sample, finer, threshold, factor))
    stability = pd.DataFrame(stable)

    replays = pd.DataFrame()
    if cfg.replay.enabled:
        picks = recordings.select(outcomes, labels, stats, cfg.replay)
        rows = outcomes[outcomes["design_id"].isin(picks["design_id"])]
        replays, files = runner.stage("replay", recordings.render, jump_slice(cfg), rows, picks)
        for name, data in files.items():
            atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
        if not replays["reproduced"].all():
            log(f"[replay] WARNING: {int((~replays['reproduced']).sum())} replays did not reproduce their sweep row")
        overview = outcomes[DESIGN_COLUMNS + ["category", "height"]]
        write_overview_recording(out / "overview.rrd", overview, PAPER_MEANS, labels.set_index("design_id")["cluster"])
        log(f"[replay] {len(replays)} recordings in {out / 'replay'}, overview {out / 'overview.rrd'}")

    engines = [str(e) for e in cfg.compare.engines]
    across = runner.stage("engines", paper_means_in_engines, jump_slice(cfg), engines, [cfg.sim.dt])

    write_table(out, "outcomes", outcomes, csv=False)
    write_table(out, "paper_means_in_engines", across)
    write_table(out, "replays", replays)
    write_table(out, "successes", solutions.merge(labels, on="design_id", how="left"))
    write_table(out, "table2", stats)
    write_table(out, "analytic", analysed)
    write_table(out, "stability", stability)
    summary = {
        "designs": len(designs),
        "successes": len(solutions),
        "categories": outcomes["category"].value_counts().to_dict(),
        "cluster_sizes": labels["cluster"].value_counts().sort_index().tolist(),
        "engine": cfg.sim.engine,
        "dt": cfg.sim.dt,
        "tendon": spec.tendon.value,
        "stability": stable,
        "com_ahead_of_toe_mm": com_offset_from_toe(robot),
        "paper_means": PAPER_MEANS,
    }
    summary["wall_time_s"] = write_report(out, cfg, designs, outcomes, solutions, labels, stats, analysed,
                                          stability, cluster_loci, replays, across, summary, runner.timings,
                                          start)
    # ----- robust designs (issue 13): one call and one report section; the lead may re-place this block -----
    if cfg.robust.enabled:
        from pipeline.study.robust import robust_section, robust_study
        robust = robust_study(runner, cfg, outcomes, out, log)
        report = out / "report.md"
        text = report.read_text() if report.exists() else ""
        section = robust_section(robust, threshold)
        atomic_write(report, lambda tmp: tmp.write_text(text.rstrip() + "\n\n" + section))
        summary["robust"] = {k: robust[k] for k in ("entered", "runs", "robust", "p_min", "seed", "time_robust_s")}
        summary["wall_time_s"] = time.perf_counter() - start
    # ----- end of the robust block -----
    atomic_write(out / "summary.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2, default=str)))
    log(f"[report] {out / 'report.md'}  ({summary['wall_time_s']:.1f} s in all)")
    return summary
