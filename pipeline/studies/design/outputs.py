"""The procedure's table and figure, each declared once (`pipeline.outputs.declared`): the writer draws them,
procedure.md shows them at its end."""

from __future__ import annotations

from pathlib import Path

from pipeline.outputs.declared import Output, table
from pipeline.studies.design.figures import loci_figure
from pipeline.studies.design.study import ProcedureResults

FILES = "Files"  # procedure.md's closing lines


def _loci(path: Path, r: ProcedureResults) -> Path:
    return loci_figure(path, r.panels, "Designs with a vertical toe force for K (dots), candidates and the grid's best")


OUTPUTS: tuple[Output, ...] = (
    Output("procedure_loci.png", ("panels",), _loci, FILES),
    table("candidates", "crouches", FILES, view=lambda r: r.candidates(), written=lambda r: len(r.crouches) > 0),
)
