"""Section 4's design procedure as a study: at each crouch, the candidates of `procedure` and, for
comparison, the grid's own study (given by the caller: the sweep is another study) with its best designs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

from pipeline.config import PipelineConfig, ProcedureStudyConfig
from pipeline.studies.design.procedure import procedure, variants


@dataclass(frozen=True)
class GridStudy:
    """What the procedure sets beside its candidates of the grid's own study at one crouch."""

    designs: int  # designs in the grid
    solutions: pd.DataFrame  # its nominal successes
    robust: pd.DataFrame | None  # its robust stages' ensemble table (None with `robust=off`)


GridRun = Callable[[PipelineConfig], GridStudy]  # the grid's study of a crouch's config (cached like any sweep)


@dataclass(frozen=True)
class ProcedureResults:
    cfg: ProcedureStudyConfig
    crouches: list[dict]  # one `procedure` result per crouch, with "grid": its GridStudy (or None)


def run_procedure(cfg: ProcedureStudyConfig, grid: GridRun, log=print) -> ProcedureResults:
    found = []
    for variant in variants(cfg, cfg.procedure.crouch):
        log(f"[design] {variant.label}: theta {list(variant.cfg.robot.crouch_deg)} deg, centre of mass "
            f"{variant.com_ahead_mm:+.1f} mm ahead of the toe")
        result = procedure(cfg, cfg.procedure, variant)
        log(f"[design] K {result['ks']} ({result['fits']} fit the region): {len(result['candidates'])} candidates")
        found.append({**result, "grid": grid(variant.cfg) if cfg.procedure.compare_grid else None})
    return ProcedureResults(cfg, found)
