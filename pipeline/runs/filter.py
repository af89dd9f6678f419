"""Stage 3: the successes of Section 3.1: lifted off, landed without falling, height > threshold.

The rule itself lives in one place, the outcome category (`pipeline.jump`: lift-off before the timeout,
height > `outcome.height_threshold`, touched down on the foot, no fall); this stage selects by it and
checks the table agrees with the rule's parts, so a disagreement can never pass silently.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.sim.outcome import ENGINE_CRASH, SUCCESS


def successes(outcomes: pd.DataFrame, threshold_mm: float) -> pd.DataFrame:
    chosen = outcomes["category"] == SUCCESS
    landed = outcomes["lifted_off"] & outcomes["landed_upright"] & ~outcomes["fell"]
    parts = landed & (outcomes["height"] > threshold_mm)
    if (chosen & ~parts).any():
        raise ValueError("outcome table: a design is categorised success but breaks the success rule")
    return outcomes.loc[chosen].reset_index(drop=True)


def jaccard(a: set, b: set) -> float:
    """How alike two sets of designs are (two empty sets: alike)."""
    return len(a & b) / len(a | b) if a | b else 1.0


def sample_failures(outcomes: pd.DataFrame, n: int, seed: int) -> pd.DataFrame:
    """Up to n failures, at random; never an engine_crash (re-simulating it would crash again)."""
    failures = outcomes[~outcomes["category"].isin((SUCCESS, ENGINE_CRASH))]
    if len(failures) <= n:
        return failures
    return failures.iloc[np.sort(np.random.default_rng(seed).choice(len(failures), n, replace=False))]
