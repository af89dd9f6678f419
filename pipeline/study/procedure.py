"""Section 4's design procedure as a study: at each crouch, the candidates of `pipeline.analyses.design` and,
for comparison, the study of the grid (cached like any study) with its best designs."""

from __future__ import annotations

from dataclasses import dataclass

from pipeline.analyses.design import procedure, variants
from pipeline.config import ProcedureStudyConfig
from pipeline.study.dag import run_study
from pipeline.study.results import StudyResults


@dataclass(frozen=True)
class ProcedureResults:
    cfg: ProcedureStudyConfig
    crouches: list[dict]  # one `analyses.design.procedure` result per crouch, with "grid": its StudyResults


def run_procedure(cfg: ProcedureStudyConfig, log=print) -> ProcedureResults:
    found = []
    for variant in variants(cfg, cfg.procedure.crouch):
        log(f"[design] {variant.label}: theta {list(variant.cfg.robot.crouch_deg)} deg, centre of mass "
            f"{variant.com_ahead_mm:+.1f} mm ahead of the toe")
        result = procedure(cfg, cfg.procedure, variant)
        log(f"[design] K {result['ks']} ({result['fits']} fit the region): {len(result['candidates'])} candidates")
        grid: StudyResults | None = run_study(variant.cfg, {}, log) if cfg.procedure.compare_grid else None
        found.append({**result, "grid": grid})
    return ProcedureResults(cfg, found)
