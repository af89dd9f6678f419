"""The tolerance margin's figure: p_success per engine against the scale of every robust range."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline.outputs.figures.canvas import save

DODGE = 0.03  # scale units between the engines' markers at one scale


def margin_figure(table: pd.DataFrame, p_min: float, title: str) -> Figure:
    """p_success and its 95 % Wilson interval against the scale s, one line per engine."""
    fig = Figure(figsize=(8.0, 4.4), layout="constrained")
    ax = fig.subplots()
    engines = list(table.groupby("engine", sort=False))
    for i, (engine, part) in enumerate(engines):
        part = part.sort_values("scale")
        x = part["scale"].to_numpy(dtype=float) + (i - (len(engines) - 1) / 2) * DODGE
        p = part["p_success"].to_numpy(dtype=float)
        # at 0 or all successes the computed bound can miss p by a rounding error, which must not draw a bar
        below = np.clip(p - part["p_low"].to_numpy(dtype=float), 0.0, None)
        above = np.clip(part["p_high"].to_numpy(dtype=float) - p, 0.0, None)
        ax.errorbar(x, p, yerr=[below, above],
                    marker="o", ms=4, capsize=3, lw=1.2, label=f"{engine} ({int(part['runs'].iloc[0])} runs each)")
    ax.axhline(p_min, color="k", ls="--", lw=1, label=f"p_min {p_min:g}")
    ax.set_xticks(np.sort(table["scale"].unique()))
    ax.set_xlabel("scale s of every range of the robust group (1: the group's own)")
    ax.set_ylabel("p_success (bars: 95 % Wilson interval)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower left")
    return fig


def margin_plot(path: Path, table: pd.DataFrame, p_min: float, title: str) -> Path:
    return save(margin_figure(table, p_min, title), path)
