"""The screening's tables, figure and summary, each declared once (`pipeline.outputs.declared`): the writer
draws them, sensitivity.md cites them in the section named here."""

from __future__ import annotations

import json
from pathlib import Path

from pipeline.atomic import atomic_write
from pipeline.outputs.declared import Output, table
from pipeline.studies.sensitivity.figures import plot_effects
from pipeline.studies.sensitivity.study import SensitivityResults
from pipeline.unknowns import active_unknowns

EFFECTS, SWEEPS = "Effects per output", "The sweeps"  # sensitivity.md's sections that show files


def summary(r: SensitivityResults) -> dict:
    """sensitivity.json: the screening's headline numbers."""
    return {"sweeps": len(r.runs), "unknowns": list(active_unknowns(r.cfg)), "designs_per_sweep": r.designs_per_sweep,
            "wall_time_s": r.wall_time_s, "ranking": r.rank["unknown"].tolist()}


def _summary_file(path: Path, r: SensitivityResults) -> None:
    atomic_write(path, lambda tmp: tmp.write_text(json.dumps(summary(r), indent=2)))


OUTPUTS: tuple[Output, ...] = (
    table("sensitivity", "table", EFFECTS),
    Output("effects.png", ("table",), lambda path, r: plot_effects(path, r.table), EFFECTS),
    table("sensitivity_runs", "runs", SWEEPS),
    Output("sensitivity.json", ("runs", "rank"), _summary_file, SWEEPS),
)
