"""The ranking of designs by their ensembles, which every report that recommends designs shares."""

from __future__ import annotations

import pandas as pd

BEST = ["p_low", "p_success", "design_id"]  # ranking of designs: highest p_low, then p_success, then lowest id


def best_designs(table: pd.DataFrame, n: int) -> pd.DataFrame:
    return table.sort_values(BEST, ascending=[False, False, True]).head(n)


def robust_set(table: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Designs whose interval lies above p_min."""
    return table[table["p_low"] > p_min]
