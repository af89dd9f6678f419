"""The search's figures and tables, each declared once (`pipeline.outputs.declared`): the writer draws them,
optimize.md cites them in the section named here."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from pipeline.outputs.declared import Output, table
from pipeline.studies.optimize.figures import optimize_figure
from pipeline.studies.optimize.study import OptimizeResults

WHAT_MATTERS, FILES = "What matters", "Files"  # optimize.md's sections that cite files


def importances_table(r: OptimizeResults) -> pd.DataFrame:
    return r.importances.rename("importance").rename_axis("parameter").reset_index()


def _search_figure(path: Path, r: OptimizeResults) -> Path:
    return optimize_figure(path, r.trials, r.importances, [int(x) for x in r.cfg.optimize.rungs], r.cfg.robust.p_min)


OUTPUTS: tuple[Output, ...] = (
    table("trials", "trials", FILES),
    table("finalists", "finalists", FILES),
    table("engines", "engines", FILES),
    table("tolerance", "tolerance", FILES),
    table("importances", "importances", WHAT_MATTERS, view=importances_table),
    table("members", "members", FILES, written=lambda r: len(r.members) > 0),
    Output("optimize.png", ("trials", "importances"), _search_figure, WHAT_MATTERS),
)
