"""Section 4's design procedure as a study: at each crouch, the candidates of `procedure` and, for
comparison, the grid's own study (given by the caller: the sweep is another study) with its best designs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import pandas as pd

from pipeline.config import PipelineConfig, ProcedureStudyConfig
from pipeline.config.design import pulley_box
from pipeline.ensembles.ranking import best_designs
from pipeline.model import statics
from pipeline.model.design import PARAMETERS
from pipeline.model.robot import MM
from pipeline.sim.spec import run_spec
from pipeline.studies.design.figures import LociPanel
from pipeline.studies.design.procedure import Crouch, GridStudy, procedure, variants

GridRun = Callable[[PipelineConfig], GridStudy]  # the grid's study of a crouch's config (cached like any sweep)


def grid_best(table: pd.DataFrame, n: int = 5) -> pd.DataFrame:
    """The grid's `n` most reliable designs (none if it has no robust ensemble)."""
    return best_designs(table, n) if "p_low" in table and len(table) else table.head(0)


def shown_best(grid: GridStudy) -> pd.DataFrame:
    """The grid's designs shown beside the candidates: its most reliable, else its first nominal successes."""
    return grid_best(grid.robust) if grid.robust is not None else grid.solutions.head(5)


def _box_mm(box: statics.Box) -> statics.Box:
    return tuple(tuple(v / MM for v in axis) for axis in box)  # type: ignore[return-value]


def loci_panel(cfg: ProcedureStudyConfig, entry: Crouch) -> LociPanel:
    """One crouch's row of the loci figure: its loci per K, the regions, the candidates and the grid's best."""
    v, table, grid = entry.variant, entry.candidates, entry.grid
    spec = run_spec(v.cfg)
    points = [table.assign(kind="candidate")[list(PARAMETERS) + ["kind"]]] if len(table) else []
    if grid is not None:
        points.append(shown_best(grid).assign(kind="grid's best")[list(PARAMETERS) + ["kind"]])
    loci = {k: statics.locus(spec.robot, spec.tendon, k, spec.p0a, spec.p3a, samples=cfg.procedure.samples) / MM
            for k in entry.ks}
    pulleys = tuple(tuple(tuple(pulley_box(p, _root_=v.cfg)) for p in axes) for axes in (("x_h", "y_h"),
                                                                                         ("x_k", "y_k")))
    return LociPanel(v.label, loci, tuple(_box_mm(b) for b in entry.boxes), pulleys,  # type: ignore[arg-type]
                     pd.concat(points, ignore_index=True) if points else pd.DataFrame())


@dataclass(frozen=True)
class ProcedureResults:
    cfg: ProcedureStudyConfig
    crouches: list[Crouch]  # one per crouch tried, each with its grid's study (with `procedure.compare_grid`)
    panels: list[LociPanel]  # the loci figure's rows, one per crouch

    def candidates(self) -> pd.DataFrame:
        """Every crouch's candidates in one table, with the crouch's label."""
        tables = [e.candidates.assign(crouch=e.variant.label) for e in self.crouches]
        return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()


def run_procedure(cfg: ProcedureStudyConfig, grid: GridRun, log=print) -> ProcedureResults:
    found = []
    for variant in variants(cfg, cfg.procedure.crouch):
        log(f"[design] {variant.label}: theta {list(variant.cfg.robot.crouch_deg)} deg, centre of mass "
            f"{variant.com_ahead_mm:+.1f} mm ahead of the toe")
        result = procedure(cfg, cfg.procedure, variant)
        log(f"[design] K {result.ks} ({result.fits} fit the region): {len(result.candidates)} candidates")
        found.append(replace(result, grid=grid(variant.cfg)) if cfg.procedure.compare_grid else result)
    return ProcedureResults(cfg, found, [loci_panel(cfg, e) for e in found])
