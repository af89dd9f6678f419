"""The design space: the four swept pulley coordinates (Section 3.1) and the grid over them."""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.config import DesignConfig, GridConfig, axis_length
from pipeline.model.robot import MM, Point

PARAMETERS = ("x_h", "y_h", "x_k", "y_k")  # [mm] P1a = (x_h, y_h) on the thigh, P2a = (x_k, y_k) on the shank


def design_points(design: DesignConfig) -> tuple[Point, Point]:
    """P1a and P2a [m] of a design given in mm."""
    return (design.x_h * MM, design.y_h * MM), (design.x_k * MM, design.y_k * MM)


def axis_values(bounds: list[float], step: float) -> np.ndarray:
    """lo, lo + step, ... up to hi; built from integer multiples so 1.5 mm steps do not drift."""
    lo = float(bounds[0])
    return np.round(lo + step * np.arange(axis_length(bounds, step)), 9)


def make_grid(cfg: GridConfig) -> pd.DataFrame:
    """One row per design: design_id and the four coordinates [mm], x_h varying slowest."""
    axes = [axis_values(getattr(cfg, name), cfg.step) for name in PARAMETERS]
    mesh = np.meshgrid(*axes, indexing="ij")
    table = pd.DataFrame({name: m.ravel() for name, m in zip(PARAMETERS, mesh, strict=True)})
    table.insert(0, "design_id", np.arange(len(table), dtype=np.int64))
    return table
