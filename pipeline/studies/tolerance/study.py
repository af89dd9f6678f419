"""One design's tolerance curve: its robust ensemble at each pulley tolerance rho (the same members at every
rho: common random numbers), p_success with its Wilson interval per rho, and the tolerance radius."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pipeline.config import DesignConfig, PipelineConfig
from pipeline.ensembles.ensemble import tolerance_curve, tolerance_radius
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec


@dataclass(frozen=True)
class ToleranceResults:
    cfg: PipelineConfig  # its robust group: the ensemble, the rhos tried and the p_min to stay above
    design_id: int
    design: DesignConfig
    curve: pd.DataFrame  # one row per rho (`tolerance_curve`)
    certified: float  # [mm] the radius keeping p_low above p_min (NaN: not even the smallest rho)
    estimated: float  # [mm] the radius keeping p_success above it


def run_tolerance(cfg: PipelineConfig, design_id: int, design: DesignConfig) -> ToleranceResults:
    jumper = Jumper(run_spec(cfg))
    try:
        curve = tolerance_curve(jumper, design, cfg.robust)
    finally:
        jumper.close()
    return ToleranceResults(cfg, design_id, design, curve, *tolerance_radius(curve, cfg.robust.p_min))


def write_tolerance(path: Path, r: ToleranceResults) -> Path:
    """The curve as CSV, with its design_id."""
    r.curve.assign(design_id=r.design_id).to_csv(path, index=False)
    return path
