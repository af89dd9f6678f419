"""The whole study as declared stages: grid -> simulate -> filter -> cluster -> analytic -> stability ->
recordings -> engines -> robust (`pipeline.study.robust.stages`; none with `robust=off`), run (or
reused) by the generic runner, then written out: tables, plots, recordings, report.md and summary.json,
all from one `StudyResults`."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.config import JumpConfig, PipelineConfig, jump_slice
from pipeline.model.design import PARAMETERS, make_grid
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.sim.spec import run_spec
from pipeline.study import plots, robust
from pipeline.study.cache import atomic_write
from pipeline.study.engines import paper_means_in_engines
from pipeline.study.executor import worker_count
from pipeline.study.replay import write_overview_recording
from pipeline.study.report import write_report
from pipeline.study.results import StudyResults
from pipeline.study.runner import ChunkJob, Runner, Stage
from pipeline.study.stages import analytic, cluster, recordings, stability
from pipeline.study.stages.filter import successes
from pipeline.study.stages.simulate import simulation
from pipeline.study.versions import run_versions

DESIGN_COLUMNS = ["design_id", *PARAMETERS]
STABILITY_CHUNK = 25  # the smallest chunk: a few hundred re-simulated designs spread over every worker
CHUNKS_PER_WORKER = 8  # larger samples: as few chunks as balance the workers (MuJoCo fills its 32 slots)


def _simulate_all(jump: JumpConfig, designs: pd.DataFrame) -> tuple[ChunkJob, pd.DataFrame, None]:
    return simulation(jump), designs, None


def spread_chunk(designs: int, workers: int, largest: int) -> int:
    """Chunk size for a stage of few designs: about CHUNKS_PER_WORKER chunks per worker, within
    [STABILITY_CHUNK, largest]: chunks of 25 leave most of MuJoCo's 32 slots idle (docs/performance.md)."""
    return max(STABILITY_CHUNK, min(largest, -(-designs // (CHUNKS_PER_WORKER * workers))))


def _finer(cfg: PipelineConfig, factor: int):
    """The chunked stage that re-simulates the stability sample at dt / factor."""
    finer = jump_slice(cfg, cfg.sim.dt / factor)

    def stage(sample: pd.DataFrame, workers: int) -> tuple[ChunkJob, pd.DataFrame, int]:
        return simulation(finer), sample[DESIGN_COLUMNS], spread_chunk(len(sample), workers, cfg.chunk_size)

    return stage


def _no_replays(*_: Any) -> tuple[pd.DataFrame, dict[str, bytes]]:
    return pd.DataFrame(), {}


def stages(cfg: PipelineConfig) -> list[Stage]:
    """The study's stages, in order; inputs name study values (`values`) or earlier stages."""
    factors = list(cfg.stability.factors)
    finer = [f"stability dt/{f}" for f in factors]
    return [
        Stage("grid", make_grid, ("grid_cfg",)),
        Stage("simulate", _simulate_all, ("jump", "grid"), chunked=True),
        Stage("filter", successes, ("simulate", "threshold")),
        Stage("cluster", cluster.cluster, ("cluster_cfg", "filter")),
        Stage("table2", cluster.report_table2, ("cluster_cfg", "filter", "cluster")),
        Stage("analytic", analytic.analyse_sample, ("spec", "analytic_cfg", "simulate", "filter")),
        Stage("loci", analytic.cluster_loci, ("spec", "analytic", "cluster", "table2")),
        Stage("stability sample", stability.sample, ("stability_cfg", "grid_cfg", "simulate", "filter")),
        *(Stage(name, _finer(cfg, f), ("stability sample", "workers"), chunked=True)
          for name, f in zip(finer, factors, strict=True)),
        Stage("stability", stability.summarise, ("stability sample", "threshold", "factors", *finer)),
        Stage("replay picks", recordings.select, ("simulate", "cluster", "table2", "replay_cfg")),
        Stage("replay", recordings.render if cfg.replay.enabled else _no_replays,
              ("jump", "simulate", "replay picks")),
        Stage("engines", paper_means_in_engines, ("jump", "engine_names", "dts")),
        *robust.stages(cfg),
    ]


def run_study(cfg: PipelineConfig, out: Path, log=print) -> dict:
    """Run (or reuse) every stage and write tables, plots, recordings and report.md into `out`."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    jump = jump_slice(cfg)
    spec = run_spec(jump)
    values = runner.run(stages(cfg), {
        "jump": jump, "spec": spec, "grid_cfg": cfg.grid, "cluster_cfg": cfg.cluster, "analytic_cfg": cfg.analytic,
        "stability_cfg": cfg.stability, "replay_cfg": cfg.replay, "threshold": cfg.outcome.height_threshold,
        "factors": list(cfg.stability.factors), "engine_names": [str(e) for e in cfg.compare.engines],
        "dts": [cfg.sim.dt], "robust_cfg": cfg.robust, "workers": worker_count(runner.executor)})
    replays, files = values["replay"]
    results = StudyResults(
        cfg=cfg, designs=values["grid"], outcomes=values["simulate"], solutions=values["filter"],
        labels=values["cluster"], table2=values["table2"], analysed=values["analytic"], loci=values["loci"],
        stability=values["stability"], replays=replays, replay_files=files, engines=values["engines"],
        com_ahead_of_toe_mm=analytic.com_offset_from_toe(spec.robot), timings=dict(runner.timings),
        elapsed_s=time.perf_counter() - start, versions=run_versions(), robust=robust.results(cfg, values))
    log(f"[filter] {len(results.solutions):,} successes of {len(results.designs):,} designs")
    if results.robust is not None:
        log(robust.headline(results.robust, len(results.outcomes), cfg.outcome.height_threshold))
    write_outputs(out, results, log)
    summary = summarise(results, time.perf_counter() - start)
    atomic_write(out / "summary.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2, default=str)))
    log(f"[report] {out / 'report.md'}  ({summary['wall_time_s']:.1f} s in all)")
    return summary


def write_table(out: Path, name: str, table: pd.DataFrame, csv: bool = True) -> None:
    atomic_write(out / f"{name}.parquet", lambda tmp: table.to_parquet(tmp, index=False, compression="zstd"))
    if csv:
        atomic_write(out / f"{name}.csv", lambda tmp: table.to_csv(tmp, index=False))


def write_outputs(out: Path, r: StudyResults, log=print) -> None:
    """Tables, plots, recordings and report.md of a finished study."""
    cfg = r.cfg
    for name, data in r.replay_files.items():
        atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
    if cfg.replay.enabled:
        if not r.replays["reproduced"].all():
            log(f"[replay] WARNING: {int((~r.replays['reproduced']).sum())} replays did not reproduce their sweep row")
        overview = r.outcomes[DESIGN_COLUMNS + ["category", "height"]]
        write_overview_recording(out / "overview.rrd", overview, PAPER_MEANS,
                                 r.labels.set_index("design_id")["cluster"])
        log(f"[replay] {len(r.replays)} recordings in {out / 'replay'}, overview {out / 'overview.rrd'}")
    write_table(out, "outcomes", r.outcomes, csv=False)
    write_table(out, "paper_means_in_engines", r.engines)
    write_table(out, "replays", r.replays)
    write_table(out, "successes", r.solutions.merge(r.labels, on="design_id", how="left"))
    write_table(out, "table2", r.table2)
    write_table(out, "analytic", r.analysed)
    write_table(out, "stability", r.stability)
    if r.robust is not None:
        robust.write_outputs(out, r.robust, r.outcomes, {p: list(getattr(cfg.grid, p)) for p in PARAMETERS})
    bounds = {p: (getattr(cfg.grid, p)[0] - 1, getattr(cfg.grid, p)[1] + 1) for p in PARAMETERS}
    plots.pairwise_scatter(out / "pairwise.png", r.solutions, r.labels, bounds)
    threshold = cfg.outcome.height_threshold
    plots.field_map(out / "height.png", r.outcomes, "height", "jump height min(max heel, max toe) [mm]",
                    level=threshold, level_label=f"threshold {threshold:g} mm", labels=r.labels)
    plots.energy_histogram(out / "energy.png", r.outcomes)
    plots.loci_plot(out / "loci.png", r.solutions, r.labels, r.loci)
    write_report(out, r)


def summarise(r: StudyResults, wall_time: float) -> dict:
    """summary.json: the headline numbers of a run."""
    return {
        "designs": len(r.designs),
        "successes": len(r.solutions),
        "categories": r.outcomes["category"].value_counts().to_dict(),
        "cluster_sizes": r.labels["cluster"].value_counts().sort_index().tolist(),
        "engine": r.cfg.sim.engine,
        "dt": r.cfg.sim.dt,
        "tendon": str(r.cfg.tendon.model),
        "stability": r.stability.to_dict("records"),
        "com_ahead_of_toe_mm": r.com_ahead_of_toe_mm,
        "paper_means": PAPER_MEANS,
        "wall_time_s": wall_time,
        "versions": r.versions,  # what these numbers came from (Python, numpy, engines, lock)
        **({"robust": robust.summary(r.robust, r.timings)} if r.robust is not None else {}),
    }
