"""A finished study written into its run directory: its declared tables, figures and recordings (`outputs`),
report.md and summary.json, all from one `SweepResults`."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.outputs.declared import write_outputs
from pipeline.studies.sweep.outputs import OUTPUTS
from pipeline.studies.sweep.report import write_report
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.robust.report import robust_summary


def write_study(out: Path, r: SweepResults, log=print) -> dict:
    """Every file of a finished study in `out`; returns summary.json's content."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    if r.cfg.replay.enabled:
        if not r.replays["reproduced"].all():
            log(f"[replay] WARNING: {int((~r.replays['reproduced']).sum())} replays did not reproduce their sweep row")
        log(f"[replay] {len(r.replays)} recordings in {out / 'replay'}, overview {out / 'overview.rrd'}")
    written = write_outputs(out, OUTPUTS, r, log)
    write_report(out, r, written)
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
        "robot": {"name": r.cfg.robot.name, "differs_from_table_1": list(r.spec.robot.differs)},
        "engine": r.cfg.sim.engine,
        "dt": r.cfg.sim.dt,
        "tendon": str(r.cfg.tendon.model),
        "stability": r.stability.to_dict("records"),
        "com_ahead_of_toe_mm": r.com_ahead_of_toe_mm,
        "locus_test": {k: None if math.isnan(v) else v for k, v in r.locus.items()},
        "paper_means": r.spec.robot.paper_means(),  # Table 2's, placed on this robot's links
        "wall_time_s": wall_time,
        "versions": r.versions,  # what these numbers came from (Python, numpy, engines, lock)
        **({"robust": robust_summary(r.robust, r.timings)} if r.robust is not None else {}),
    }
