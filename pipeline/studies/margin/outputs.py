"""The margin's figure and tables, each declared once (`pipeline.outputs.declared`): the writer draws them,
margin.md lists them under its Files."""

from __future__ import annotations

from pathlib import Path

from pipeline.outputs.declared import Output, table
from pipeline.studies.margin.figures import margin_plot
from pipeline.studies.margin.study import MarginResults

FILES = "Files"  # margin.md's line that names its files


def _margin_figure(path: Path, r: MarginResults) -> Path:
    return margin_plot(path, r.table, r.cfg.robust.p_min, f"{r.cfg.robot.name}: p_success as every range is scaled")


OUTPUTS: tuple[Output, ...] = (
    table("margin", "table", FILES),
    table("margin_scale", "scales", FILES),
    table("margin_factors", "factors", FILES),
    table("margin_members", "members", FILES),
    Output("margin.png", ("table",), _margin_figure, FILES),
)
