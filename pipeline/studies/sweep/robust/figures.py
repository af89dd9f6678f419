"""Figures of the robust stage: p_success over the design space and against the pulley tolerance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.outputs.figures.canvas import save
from pipeline.studies.sweep.figures import SLICES, mark_paper

DODGE = 0.4  # of the smallest gap between tried rhos: the width the designs' markers at one rho spread over


def p_success_figure(table: pd.DataFrame, outcomes: pd.DataFrame, bounds: dict, p_min: float,
                     means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Figure:
    """Two readable projections: for each (x_h, y_h) the best p_success over (x_k, y_k), and vice versa;
    designs not entering the ensemble count as 0; robust designs ringed; the paper's means as named stars."""
    full = outcomes[["design_id", *PARAMETERS]].merge(table[["design_id", "p_success", "p_low"]], on="design_id",
                                                      how="left").fillna({"p_success": 0.0, "p_low": 0.0})
    fig = Figure(figsize=(12, 5), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, (a, b) in zip(axes, SLICES, strict=True):
        pivot = full.groupby([b, a])["p_success"].max().unstack()
        mesh = ax.pcolormesh(pivot.columns, pivot.index, pivot.to_numpy(), shading="nearest", cmap="magma",
                             vmin=0, vmax=1)
        robust = full[full["p_low"] > p_min]
        if len(robust):
            ax.scatter(robust[a], robust[b], s=30, facecolor="none", edgecolor="cyan",
                       label=f"robust (p_low > {p_min:g})")
            ax.legend(loc="lower right", fontsize=8)
        mark_paper(ax, a, b, means=means)
        ax.set_xlim(*bounds[a])
        ax.set_ylim(*bounds[b])
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
        ax.set_title("best p_success over the other two coordinates")
        fig.colorbar(mesh, ax=ax, label="p_success")
    fig.suptitle("Probability of success under the robust ensemble; paper's Table 2 means (stars)")
    return fig


def p_success_map(path: Path, table: pd.DataFrame, outcomes: pd.DataFrame, bounds: dict, p_min: float,
                  means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Path:
    return save(p_success_figure(table, outcomes, bounds, p_min, means), path)


def tolerance_figure(tolerance: pd.DataFrame, p_min: float) -> Figure:
    """p_success and its 95 % interval (error bars) against the pulley tolerance rho, one line per design,
    each design's markers side by side at every rho so that equal curves (all zero on a small grid) stay
    apart; designs that never succeed say so in the legend."""
    fig = Figure(figsize=(9.5, 4.6), layout="constrained")
    ax = fig.subplots()
    curves = list(tolerance.groupby(["design_id", "label"], sort=False))
    rhos = np.sort(tolerance["rho"].unique())
    gap = float(np.diff(rhos).min()) if len(rhos) > 1 else 1.0
    step = DODGE * gap / max(len(curves), 1)
    for i, ((design_id, label), curve) in enumerate(curves):
        curve = curve.sort_values("rho")
        x = curve["rho"].to_numpy(dtype=float) + (i - (len(curves) - 1) / 2) * step
        p = curve["p_success"].to_numpy(dtype=float)
        never = ": no success at any rho" if not curve["successes"].any() else ""
        ax.errorbar(x, p, yerr=[p - curve["p_low"].to_numpy(dtype=float), curve["p_high"].to_numpy(dtype=float) - p],
                    marker="o", ms=4, capsize=3, lw=1.2, label=f"{label} (design {design_id}){never}")
    ax.axhline(p_min, color="k", ls="--", lw=1, label=f"p_min {p_min:g}")
    ax.set_xticks(rhos)
    ax.set_xlabel("pulley tolerance rho [mm] (+- per coordinate)")
    ax.set_ylabel("p_success (bars: 95 % Wilson interval)")
    ax.set_ylim(-0.02, 1)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the axes, never over a curve
    return fig


def tolerance_plot(path: Path, tolerance: pd.DataFrame, p_min: float) -> Path:
    return save(tolerance_figure(tolerance, p_min), path)
