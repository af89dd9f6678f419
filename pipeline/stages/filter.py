"""Stage 3: the successes of Section 3.1: lifted off, landed without falling, height > threshold."""

from __future__ import annotations

import pandas as pd


def successes(outcomes: pd.DataFrame, threshold_mm: float) -> pd.DataFrame:
    mask = outcomes["lifted_off"] & outcomes["landed_upright"] & ~outcomes["fell"] & (outcomes["height"] > threshold_mm)
    return outcomes.loc[mask.fillna(False).astype(bool)].reset_index(drop=True)
