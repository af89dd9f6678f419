"""The sweep's tables, figures and recordings, each declared once (`pipeline.outputs.declared`): the writer
draws them, report.md shows or cites them in the section named here. The robust stages' own are at the end."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from pipeline.model.design import DESIGN_COLUMNS, PARAMETERS
from pipeline.outputs.declared import Output, files, table
from pipeline.studies.sweep import figures
from pipeline.studies.sweep.overview import write_overview_recording
from pipeline.studies.sweep.results import SweepResults
from pipeline.studies.sweep.robust import figures as robust_figures
from pipeline.studies.sweep.robust.p_success import write_robust_overview

OUTCOMES, SECTION4, HONESTY = "Outcomes over the grid", "Section 4", "Numerical honesty"  # report.md's sections
ENGINES, REPLAYS, FILES, ROBUST = "Across engines", "Replays", "Files", "Robust designs"


def bounds(r: SweepResults) -> dict[str, list[float]]:
    """The grid's box per design parameter [mm]."""
    return {p: list(getattr(r.cfg.grid, p)) for p in PARAMETERS}


def _pairwise(path: Path, r: SweepResults) -> None:
    margins = {p: (lo - 1, hi + 1) for p, (lo, hi) in bounds(r).items()}
    figures.pairwise_scatter(path, r.solutions, r.labels, margins, r.spec.robot.paper_means())


def _height(path: Path, r: SweepResults) -> None:
    threshold = r.cfg.outcome.height_threshold
    figures.field_map(path, r.outcomes, "height", "jump height min(max heel, max toe) [mm]", level=threshold,
                      level_label=f"threshold {threshold:g} mm", labels=r.labels, means=r.spec.robot.paper_means())


def _loci(path: Path, r: SweepResults) -> None:
    figures.loci_plot(path, r.solutions, r.labels, r.loci, bounds(r), r.spec.robot.paper_means())


def _overview(path: Path, r: SweepResults) -> None:
    write_overview_recording(path, r.outcomes[DESIGN_COLUMNS + ["category", "height"]], r.spec.robot.paper_means(),
                             r.labels.set_index("design_id")["cluster"])


def _successes(r: SweepResults) -> pd.DataFrame:
    return r.solutions.merge(r.labels, on="design_id", how="left")


def _replayed(r: SweepResults) -> bool:
    return r.cfg.replay.enabled


def _robust(r: SweepResults) -> bool:
    return r.robust is not None


def _p_success(path: Path, r: SweepResults) -> None:
    rr = r.robust
    robust_figures.p_success_map(path, rr.table, r.outcomes, bounds(r), rr.rc.p_min, r.spec.robot.paper_means())


def _robust_overview(path: Path, r: SweepResults) -> None:
    write_robust_overview(path, r.robust.table, r.spec.robot.paper_means())


OUTPUTS: tuple[Output, ...] = (
    Output("pairwise.png", ("solutions", "labels"), _pairwise, OUTCOMES),
    Output("height.png", ("outcomes", "labels"), _height, OUTCOMES),
    Output("locus_distance.png", ("analysed",),
           lambda path, r: figures.locus_distance_figure(path, r.analysed, r.cfg.outcome.height_threshold), SECTION4),
    Output("loci.png", ("solutions", "labels", "loci"), _loci, SECTION4),
    Output("energy.png", ("outcomes",), lambda path, r: figures.energy_histogram(path, r.outcomes), HONESTY),
    table("paper_means_in_engines", "engines", ENGINES),
    files("replay/", "replay_files", REPLAYS),
    Output("overview.rrd", ("outcomes", "labels"), _overview, REPLAYS, written=_replayed),
    table("replays", "replays", REPLAYS),
    table("outcomes", "outcomes", FILES, csv=False),
    table("successes", "solutions", FILES, view=_successes),
    table("table2", "table2", FILES),
    table("analytic", "analysed", FILES),
    table("stability", "stability", FILES),
    # the robust stages' (robust=off: none)
    table("robust", "robust", ROBUST, view=lambda r: r.robust.table.merge(r.robust.labels, on="design_id", how="left"),
          written=_robust, csv=False),
    table("robust_table2", "robust", ROBUST, view=lambda r: r.robust.table2, written=_robust),
    table("robust_paper_means", "robust", ROBUST, view=lambda r: r.robust.paper, written=_robust),
    table("robust_tolerance", "robust", ROBUST, view=lambda r: r.robust.tolerance, written=_robust),
    Output("robust_tolerance.png", ("robust",),
           lambda path, r: robust_figures.tolerance_plot(path, r.robust.tolerance, r.robust.rc.p_min), ROBUST,
           written=lambda r: r.robust is not None and len(r.robust.tolerance) > 0),
    Output("robust_p_success.png", ("robust", "outcomes"), _p_success, ROBUST, written=_robust),
    Output("robust_overview.rrd", ("robust",), _robust_overview, ROBUST, written=_robust),
    files("replay/robust_*_members.rrd", "robust", ROBUST, view=lambda r: r.robust.recording_files,
          written=lambda r: r.robust is not None and len(r.robust.recording_files) > 0),
)
