"""Stage 1: the designs to simulate (Section 3.1's 4-D box of pulley positions)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from pipeline.config import GridConfig

PARAMETERS = ("x_h", "y_h", "x_k", "y_k")


def axis_values(bounds: list[float], step: float) -> np.ndarray:
    """lo, lo + step, ... up to hi; built from integer multiples so 1.5 mm steps do not drift."""
    lo, hi = float(bounds[0]), float(bounds[1])
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return np.round(lo + step * np.arange(n), 9)


def make_grid(cfg: GridConfig) -> pd.DataFrame:
    """One row per design: design_id and the four coordinates [mm], x_h varying slowest."""
    axes = [axis_values(getattr(cfg, name), cfg.step) for name in PARAMETERS]
    mesh = np.meshgrid(*axes, indexing="ij")
    table = pd.DataFrame({name: m.ravel() for name, m in zip(PARAMETERS, mesh, strict=True)})
    table.insert(0, "design_id", np.arange(len(table), dtype=np.int64))
    return table
