"""The comparison's tables and figures, each declared once (`pipeline.outputs.declared`): the writer draws them,
engines.md shows them in the section named here. One disagreement figure per timestep compared."""

from __future__ import annotations

from pathlib import Path

from pipeline.outputs.declared import Output, table
from pipeline.studies.compare.figures import disagreement_plot
from pipeline.studies.compare.study import CompareResults

PAIRS, MEANS, DISAGREE = "Pairs", "Paper means", "Disagreements"  # engines.md's sections that show files


def _disagreement(dt: float) -> Output:
    def draw(path: Path, r: CompareResults) -> None:
        disagreement_plot(path, r.tables, str(r.cfg.compare.engines[0]), dt)

    return Output(f"disagreement_dt{dt * 1e3:g}ms.png", ("tables",), draw, DISAGREE)


def outputs(r: CompareResults) -> tuple[Output, ...]:
    return (table("engines", "pairs_all", PAIRS), table("engines_paper_means", "paper_means", MEANS),
            *(_disagreement(dt) for dt in r.cfg.compare.dts))
