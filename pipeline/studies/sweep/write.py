"""A finished study written into its run directory: tables, figures, recordings, report.md and summary.json,
all from one `SweepResults`."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from pipeline.atomic import atomic_write, write_table
from pipeline.model.design import DESIGN_COLUMNS, PARAMETERS
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep import figures
from pipeline.studies.sweep.analytic import locus_test
from pipeline.studies.sweep.overview import write_overview_recording
from pipeline.studies.sweep.report import write_report
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.robust.report import robust_summary, write_robust_files


def write_study(out: Path, r: SweepResults, log=print) -> dict:
    """Every file of a finished study in `out`; returns summary.json's content."""
    cfg, start = r.cfg, time.perf_counter()
    means = r.spec.robot.paper_means()  # Table 2's means on this robot's links
    out.mkdir(parents=True, exist_ok=True)
    for name, data in r.replay_files.items():
        atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
    if cfg.replay.enabled:
        if not r.replays["reproduced"].all():
            log(f"[replay] WARNING: {int((~r.replays['reproduced']).sum())} replays did not reproduce their sweep row")
        overview = r.outcomes[DESIGN_COLUMNS + ["category", "height"]]
        write_overview_recording(out / "overview.rrd", overview, means,
                                 r.labels.set_index("design_id")["cluster"])
        log(f"[replay] {len(r.replays)} recordings in {out / 'replay'}, overview {out / 'overview.rrd'}")
    write_table(out, "outcomes", r.outcomes, csv=False)
    write_table(out, "paper_means_in_engines", r.engines)
    write_table(out, "replays", r.replays)
    write_table(out, "successes", r.solutions.merge(r.labels, on="design_id", how="left"))
    write_table(out, "table2", r.table2)
    write_table(out, "analytic", r.analysed)
    write_table(out, "stability", r.stability)
    bounds = {p: list(getattr(cfg.grid, p)) for p in PARAMETERS}
    if r.robust is not None:
        write_robust_files(out, r.robust, r.outcomes, bounds, means)
    margins = {p: (lo - 1, hi + 1) for p, (lo, hi) in bounds.items()}
    figures.pairwise_scatter(out / "pairwise.png", r.solutions, r.labels, margins, means)
    threshold = cfg.outcome.height_threshold
    figures.field_map(out / "height.png", r.outcomes, "height", "jump height min(max heel, max toe) [mm]",
                      level=threshold, level_label=f"threshold {threshold:g} mm", labels=r.labels, means=means)
    figures.energy_histogram(out / "energy.png", r.outcomes)
    figures.loci_plot(out / "loci.png", r.solutions, r.labels, r.loci, bounds, means)
    figures.locus_distance_figure(out / "locus_distance.png", r.analysed, threshold)
    write_report(out, r)
    summary = summarise(r, r.elapsed_s + time.perf_counter() - start)
    atomic_write(out / "summary.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2, default=str)))
    log(f"[report] {out / 'report.md'}  ({summary['wall_time_s']:.1f} s in all)")
    return summary


def summarise(r: SweepResults, wall_time: float) -> dict:
    """summary.json: the headline numbers of a run."""
    return {
        "designs": len(r.designs),
        "successes": len(r.solutions),
        "categories": r.outcomes["category"].value_counts().to_dict(),
        "cluster_sizes": r.labels["cluster"].value_counts().sort_index().tolist(),
        "robot": {"name": r.cfg.robot.name, "differs_from_table_1": list(run_spec(r.cfg).robot.differs)},
        "engine": r.cfg.sim.engine,
        "dt": r.cfg.sim.dt,
        "tendon": str(r.cfg.tendon.model),
        "stability": r.stability.to_dict("records"),
        "com_ahead_of_toe_mm": r.com_ahead_of_toe_mm,
        "locus_test": {k: None if math.isnan(v) else v for k, v in locus_test(r.analysed).items()},
        "paper_means": r.spec.robot.paper_means(),  # Table 2's, placed on this robot's links
        "wall_time_s": wall_time,
        "versions": r.versions,  # what these numbers came from (Python, numpy, engines, lock)
        **({"robust": robust_summary(r.robust, r.timings)} if r.robust is not None else {}),
    }
