"""Morris's effects drawn: mu* per unknown for every output, and mean height's Morris plane."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from pipeline.outputs.figures.canvas import save
from pipeline.unknowns import METRICS


def plot_effects(path: Path, table: pd.DataFrame) -> Path:
    """mu* against sigma per output (Morris's plane), and a bar chart of mu* per unknown."""
    outputs = list(METRICS)
    fig = Figure(figsize=(18, 8))
    axes = fig.subplots(2, 4)
    for ax, metric in zip(axes.ravel(), outputs, strict=False):
        sub = table[table["output"] == metric].sort_values("mu_star")
        ax.barh(sub["unknown"], sub["mu_star"], xerr=sub["sigma"].fillna(0), color="tab:blue", alpha=0.7)
        ax.set_title(f"{metric}: mu* (bar) +- sigma")
        ax.tick_params(axis="y", labelsize=7)
    ax = axes.ravel()[-1]
    sub = table[table["output"] == "mean_height"]
    ax.scatter(sub["mu_star"], sub["sigma"])
    for _, r in sub.iterrows():
        ax.annotate(r["unknown"], (r["mu_star"], r["sigma"]), fontsize=7)
    ax.set_xlabel("mu* [mm]")
    ax.set_ylabel("sigma [mm]")
    ax.set_title("mean_height: Morris plane")
    fig.tight_layout()
    save(fig, path, dpi=100)
    return path
