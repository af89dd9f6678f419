"""The design space: the four swept pulley coordinates (Section 3.1) and the grid over them."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from pipeline.config import PARAMETERS, DesignConfig, GridConfig, axis_length
from pipeline.model.robot import MM, Point

DESIGN_COLUMNS = ["design_id", *PARAMETERS]  # a design's columns in every table

__all__ = ["DESIGN_COLUMNS", "PARAMETERS", "axis_values", "design_of", "design_of_points", "design_points", "make_grid"]


def design_points(design: DesignConfig) -> tuple[Point, Point]:
    """P1a and P2a [m] of a design given in mm."""
    return (design.x_h * MM, design.y_h * MM), (design.x_k * MM, design.y_k * MM)


def design_of_points(p1a: Point, p2a: Point) -> DesignConfig:
    """The design [mm] whose pulleys are P1a, P2a [m]."""
    return DesignConfig(p1a[0] / MM, p1a[1] / MM, p2a[0] / MM, p2a[1] / MM)


def design_of(row: Any) -> DesignConfig:
    """The design of a table row (a namedtuple from `itertuples` or a Series) with the four coordinates."""
    get = row.get if isinstance(row, pd.Series | dict) else lambda name: getattr(row, name)
    return DesignConfig(*(float(get(p)) for p in PARAMETERS))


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
