"""Section 4's design procedure as a study: at each crouch, the candidates of `procedure` and, for
comparison, the grid's own study (given by the caller: the sweep is another study) with its best designs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from pipeline.config import PipelineConfig, ProcedureStudyConfig
from pipeline.studies.design.procedure import Crouch, GridStudy, procedure, variants

GridRun = Callable[[PipelineConfig], GridStudy]  # the grid's study of a crouch's config (cached like any sweep)


@dataclass(frozen=True)
class ProcedureResults:
    cfg: ProcedureStudyConfig
    crouches: list[Crouch]  # one per crouch tried, each with its grid's study (with `procedure.compare_grid`)


def run_procedure(cfg: ProcedureStudyConfig, grid: GridRun, log=print) -> ProcedureResults:
    found = []
    for variant in variants(cfg, cfg.procedure.crouch):
        log(f"[design] {variant.label}: theta {list(variant.cfg.robot.crouch_deg)} deg, centre of mass "
            f"{variant.com_ahead_mm:+.1f} mm ahead of the toe")
        result = procedure(cfg, cfg.procedure, variant)
        log(f"[design] K {result.ks} ({result.fits} fit the region): {len(result.candidates)} candidates")
        found.append(replace(result, grid=grid(variant.cfg)) if cfg.procedure.compare_grid else result)
    return ProcedureResults(cfg, found)
