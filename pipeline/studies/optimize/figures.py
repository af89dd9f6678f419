"""The search for a robot that lands, in one figure: each trial's p_low at the rung it reached, and the
parameters' importances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline.outputs.figures.canvas import save


def optimize_figure(path: Path, trials: pd.DataFrame, importances: pd.Series, rungs: list[int],
                    p_min: float) -> Path:
    """Left: p_low per trial coloured by the runs it reached, the best so far as a line; right: fANOVA
    importances (of p_low at the first rung)."""
    fig = Figure(figsize=(13, 4.6), layout="constrained")
    history, bars = fig.subplots(1, 2, width_ratios=[2, 1])
    valid = trials[trials["runs"].notna()] if "runs" in trials else trials.head(0)
    for rung, colour in zip(rungs, ("0.75", "tab:blue", "tab:orange", "tab:red", "tab:purple"), strict=False):
        at = valid[valid["runs"] == rung]
        history.scatter(at["trial"], at["p_low"], s=6 if rung == rungs[-1] else 3, color=colour,
                        label=f"{rung} runs ({len(at)})")
    full = valid[valid["runs"] == rungs[-1]].sort_values("trial")
    if len(full):
        history.step(full["trial"], np.maximum.accumulate(full["p_low"].to_numpy()), where="post", color="k",
                     lw=1, label="best p_low so far")
    history.axhline(p_min, color="tab:green", ls="--", lw=1, label=f"p_min {p_min:g}")
    history.set(xlabel="trial", ylabel="Wilson lower bound of p_success", ylim=(-0.02, 1.0),
                title="each trial at the rung it reached")
    history.legend(loc="upper left", fontsize=8)
    ordered = importances.sort_values()
    bars.barh(list(ordered.index), ordered.to_numpy(), color="tab:blue")
    bars.set(xlabel="importance (fANOVA)", title=f"what decides p_low at {rungs[0]} runs")
    return save(fig, path)
