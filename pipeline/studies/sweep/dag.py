"""The whole study as declared stages: grid -> simulate -> filter -> cluster -> analytic -> stability ->
recordings -> engines -> robust (none with `robust=off`), run or reused by the generic runner, gathered
into one `SweepResults` (`write.write_study` writes it out)."""

from __future__ import annotations

import time
from typing import Any

import pandas as pd

from pipeline.config import PipelineConfig
from pipeline.execution.executor import worker_count
from pipeline.execution.runner import ChunkJob, Runner, Stage
from pipeline.execution.versions import run_versions
from pipeline.model import statics
from pipeline.model.design import DESIGN_COLUMNS, make_grid
from pipeline.model.robot import MM
from pipeline.runs import cluster
from pipeline.runs.engines import paper_means_in_engines
from pipeline.runs.filter import successes
from pipeline.runs.simulate import simulation
from pipeline.sim.engine_specs import engine_specs
from pipeline.sim.spec import RunSpec, run_spec
from pipeline.studies.sweep import analytic, replays, stability
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.robust import stages as robust
from pipeline.studies.sweep.robust.select import headline

STABILITY_CHUNK = 25  # the smallest chunk: a few hundred re-simulated designs spread over every worker
CHUNKS_PER_WORKER = 8  # larger samples: as few chunks as balance the workers (MuJoCo fills its 32 slots)


def _simulate_all(spec: RunSpec, designs: pd.DataFrame) -> tuple[ChunkJob, pd.DataFrame, None]:
    return simulation(spec), designs, None


def spread_chunk(designs: int, workers: int, largest: int) -> int:
    """Chunk size for a stage of few designs: about CHUNKS_PER_WORKER chunks per worker, within
    [STABILITY_CHUNK, largest] (small chunks leave MuJoCo's native slots idle)."""
    return max(STABILITY_CHUNK, min(largest, -(-designs // (CHUNKS_PER_WORKER * workers))))


def _finer(factor: int, chunk_size: int):
    """The chunked stage that re-simulates the stability sample at dt / factor."""
    def stage(spec: RunSpec, sample: pd.DataFrame, workers: int) -> tuple[ChunkJob, pd.DataFrame, int]:
        return (simulation(spec.with_dt(spec.dt / factor)), sample[DESIGN_COLUMNS],
                spread_chunk(len(sample), workers, chunk_size))

    return stage


def _no_replays(*_: Any) -> tuple[pd.DataFrame, dict[str, bytes]]:
    return pd.DataFrame(), {}


def stages(cfg: PipelineConfig) -> list[Stage]:
    """The study's stages, in order; inputs name study values (`run_study`) or earlier stages."""
    factors = list(cfg.stability.factors)
    finer = [f"stability dt/{f}" for f in factors]
    return [
        Stage("grid", make_grid, ("grid_cfg",)),
        Stage("simulate", _simulate_all, ("spec", "grid"), chunked=True),
        Stage("filter", successes, ("simulate", "threshold")),
        Stage("cluster", cluster.cluster, ("cluster_cfg", "filter")),
        Stage("table2", cluster.report_table2, ("cluster_cfg", "filter", "cluster")),
        Stage("analytic", analytic.analyse_sample, ("spec", "analytic_cfg", "simulate", "filter", "threshold")),
        Stage("loci", analytic.cluster_loci, ("spec", "analytic", "cluster", "table2")),
        Stage("stability sample", stability.sample, ("stability_cfg", "grid_cfg", "simulate", "filter")),
        *(Stage(name, _finer(f, cfg.chunk_size), ("spec", "stability sample", "workers"), chunked=True)
          for name, f in zip(finer, factors, strict=True)),
        Stage("stability", stability.summarise, ("stability sample", "threshold", "factors", *finer)),
        Stage("replay picks", replays.select, ("simulate", "cluster", "table2", "replay_cfg")),
        Stage("replay", replays.render if cfg.replay.enabled else _no_replays,
              ("spec", "simulate", "replay picks")),
        Stage("engines", paper_means_in_engines, ("engine_specs",)),
        *robust.stages(cfg),
    ]


def run_study(cfg: PipelineConfig, engines: dict[str, RunSpec] | None = None, log=print) -> SweepResults:
    """Run (or reuse) every stage; `engines`: the runs the paper's means are run in (None: each engine of
    `compare.engines` with its own settings; {}: none)."""
    start = time.perf_counter()
    engines = engine_specs(cfg, cfg.compare.engines) if engines is None else engines
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    spec = run_spec(cfg).sweep_key()
    values = runner.run(stages(cfg), {
        "spec": spec, "grid_cfg": cfg.grid, "cluster_cfg": cfg.cluster, "analytic_cfg": cfg.analytic,
        "stability_cfg": cfg.stability, "replay_cfg": cfg.replay, "threshold": cfg.outcome.height_threshold,
        "factors": list(cfg.stability.factors), "engine_specs": engines, "robust_cfg": cfg.robust,
        "workers": worker_count(runner.executor)})
    replays, files = values["replay"]
    results = SweepResults(
        cfg=cfg, spec=spec, designs=values["grid"], outcomes=values["simulate"], solutions=values["filter"],
        labels=values["cluster"], table2=values["table2"], analysed=values["analytic"],
        locus=analytic.locus_test(values["analytic"]), loci=values["loci"],
        stability=values["stability"], replays=replays, replay_files=files, engines=values["engines"],
        com_ahead_of_toe_mm=statics.com_ahead_of_toe(spec.robot) / MM, timings=dict(runner.timings),
        elapsed_s=time.perf_counter() - start, versions=run_versions(), robust=robust.results(cfg, values))
    log(f"[filter] {len(results.solutions):,} successes of {len(results.designs):,} designs")
    if results.robust is not None:
        log(headline(results.robust, len(results.outcomes), cfg.outcome.height_threshold))
    return results
