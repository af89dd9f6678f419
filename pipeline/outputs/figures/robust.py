"""Figures and the Rerun overview of the robust stage (issue 13): p_success over the design space."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.outputs.figures.canvas import save


def p_success_map(path: Path, table: pd.DataFrame, outcomes: pd.DataFrame, bounds: dict, p_min: float) -> Path:
    """Two readable projections: for each (x_h, y_h) the best p_success over (x_k, y_k), and vice versa;
    designs not entering the ensemble count as 0; robust designs ringed; the paper's means as stars."""
    full = outcomes[["design_id", *PARAMETERS]].merge(table[["design_id", "p_success", "p_low"]], on="design_id",
                                                      how="left").fillna({"p_success": 0.0, "p_low": 0.0})
    fig = Figure(figsize=(12, 5))
    axes = fig.subplots(1, 2)
    for ax, (a, b) in zip(axes, [("x_h", "y_h"), ("x_k", "y_k")], strict=True):
        pivot = full.groupby([b, a])["p_success"].max().unstack()
        mesh = ax.pcolormesh(pivot.columns, pivot.index, pivot.to_numpy(), shading="nearest", cmap="magma",
                             vmin=0, vmax=1)
        robust = full[full["p_low"] > p_min]
        if len(robust):
            ax.scatter(robust[a], robust[b], s=30, facecolor="none", edgecolor="cyan",
                       label=f"robust (p_low > {p_min:g})")
            ax.legend(loc="lower right", fontsize=8)
        for k, mean in PAPER_MEANS.items():
            x, y = mean[PARAMETERS.index(a)], mean[PARAMETERS.index(b)]
            ax.scatter(x, y, marker="*", s=180, edgecolor="k", facecolor="gold", zorder=5)
            ax.annotate(f"P{k}", (x, y), fontsize=8, color="white")
        ax.set_xlim(*bounds[a])
        ax.set_ylim(*bounds[b])
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
        ax.set_title("best p_success over the other two coordinates")
        fig.colorbar(mesh, ax=ax, label="p_success")
    fig.suptitle("Probability of success under the robust ensemble; paper's Table 2 means (stars)")
    return save(fig, path)


def tolerance_plot(path: Path, tolerance: pd.DataFrame, p_min: float) -> Path:
    """p_success (and its 95 % interval) against the pulley tolerance rho, one line per design."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for (design_id, label), curve in tolerance.groupby(["design_id", "label"], sort=False):
        curve = curve.sort_values("rho")
        line, = ax.plot(curve["rho"], curve["p_success"], marker="o", label=f"{label} (design {design_id})")
        ax.fill_between(curve["rho"], curve["p_low"], curve["p_high"], color=line.get_color(), alpha=0.15)
    ax.axhline(p_min, color="k", ls="--", lw=1, label=f"p_min {p_min:g}")
    ax.set_xlabel("pulley tolerance rho [mm] (+- per coordinate)")
    ax.set_ylabel("p_success")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    return save(fig, path)
