"""PNG figures of the report (matplotlib, Agg). Each function writes one file atomically."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.outputs.figures.canvas import save

SLICES = (("x_h", "y_h"), ("x_k", "y_k"))  # the thigh pulley's plane, then the shank pulley's
PAPER_STYLE = {"marker": "*", "s": 220, "edgecolor": "k", "facecolor": "gold", "linewidth": 0.8, "zorder": 6}
NO_VALUE = "0.85"  # axes background: cells without a finite value (degenerate or NaN) show through


def cluster_colour(label: int) -> tuple[float, float, float, float]:
    """One fixed colour per cluster label (1, 2, ...), shared by every figure so a cluster reads the same."""
    return colormaps["tab10"]((int(label) - 1) % 10)


def _with_clusters(solutions: pd.DataFrame, labels: pd.DataFrame | None) -> pd.DataFrame:
    """Successes with their `cluster` column (labels matched on design_id); empty inputs stay empty."""
    if labels is None or solutions.empty or labels.empty:
        return solutions.iloc[0:0].assign(cluster=pd.Series(dtype="int64"))
    return solutions.drop(columns="cluster", errors="ignore").merge(labels[["design_id", "cluster"]], on="design_id")


def _mark_paper(ax, a: str, b: str) -> None:
    """The paper's Table 2 means as stars, each named beside (not on) its star."""
    for k, mean in PAPER_MEANS.items():
        x, y = mean[PARAMETERS.index(a)], mean[PARAMETERS.index(b)]
        ax.scatter(x, y, **PAPER_STYLE)
        ax.annotate(f"P{k}", (x, y), xytext=(6, 4), textcoords="offset points", fontsize=8, weight="bold")


def _mark_clusters(ax, clustered: pd.DataFrame, a: str, b: str, size: float) -> None:
    for label, group in clustered.groupby("cluster"):
        ax.scatter(group[a], group[b], s=size, color=cluster_colour(label), edgecolor="k", linewidth=0.4, zorder=5)


def _legend_handles(clustered: pd.DataFrame) -> list:
    """A discrete legend: the paper's means, then one entry per cluster of ours with its size."""
    handles = [Line2D([], [], ls="", marker="*", markersize=13, markerfacecolor="gold", markeredgecolor="k",
                      label="paper's Table 2 means (P1-P4)")]
    sizes = clustered["cluster"].value_counts().sort_index()
    handles += [Line2D([], [], ls="", marker="o", markersize=6, markerfacecolor=cluster_colour(k), markeredgecolor="k",
                       label=f"our cluster {k} ({n} design{'s' if n != 1 else ''})") for k, n in sizes.items()]
    if sizes.empty:
        handles.append(Line2D([], [], ls="", label="(no successes, no clusters of ours)"))
    return handles


def pairwise_scatter(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, bounds: dict) -> Path:
    """Successes in every pair of the four parameters, coloured by cluster; paper means as stars."""
    data = _with_clusters(solutions, labels)
    fig = Figure(figsize=(13, 8), layout="constrained")
    axes = fig.subplots(2, 3)
    for ax, (a, b) in zip(axes.ravel(), combinations(PARAMETERS, 2), strict=True):
        _mark_clusters(ax, data, a, b, size=14)
        _mark_paper(ax, a, b)
        ax.set_xlim(*bounds[a])
        ax.set_ylim(*bounds[b])
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
    handles = _legend_handles(data)
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=9)
    n = len(data)
    fig.suptitle(f"{n} successful design{'s' if n != 1 else ''} (dots, by our Ward cluster) and the paper's "
                 "cluster means (stars), in every pair of pulley coordinates")
    return save(fig, path)


def field_slice(outcomes: pd.DataFrame, column: str, a: str, b: str) -> pd.DataFrame:
    """Max of `column` over the other two coordinates at each (a, b): the best any design there achieves.

    Rows are b, columns a (both sorted); NaN where no design has a finite value (degenerate or all NaN)."""
    sim = outcomes[outcomes["category"] != "degenerate_geometry"]
    values = pd.to_numeric(sim[column], errors="coerce")
    pivot = values.groupby([sim[b], sim[a]]).max().unstack()
    full = pd.Index(np.sort(outcomes[a].unique()), name=a), pd.Index(np.sort(outcomes[b].unique()), name=b)
    return pivot.reindex(index=full[1], columns=full[0])


def field_map(path: Path, outcomes: pd.DataFrame, column: str, label: str, *, cmap: str = "viridis",
              level: float | None = None, level_label: str | None = None, labels: pd.DataFrame | None = None,
              vmin: float | None = None, vmax: float | None = None) -> Path:
    """A per-design quantity (`column`: jump height, later p_success) over the design space, in two slices a
    reader needs no code for: the thigh pulley's (x_h, y_h) and the shank pulley's (x_k, y_k) plane, each
    pixel the max over the other two coordinates. Paper means as stars, our clusters as coloured dots with
    a discrete legend, an optional contour at `level` (e.g. the height threshold)."""
    clustered = _with_clusters(outcomes[outcomes["category"] == "success"], labels)
    fig = Figure(figsize=(13, 5.6), layout="constrained")
    axes = fig.subplots(1, 2)
    slices = {ab: field_slice(outcomes, column, *ab) for ab in SLICES}
    finite = np.concatenate([s.to_numpy().ravel() for s in slices.values()])
    finite = finite[np.isfinite(finite)]
    lo = vmin if vmin is not None else (float(finite.min()) if len(finite) else 0.0)
    hi = vmax if vmax is not None else (float(finite.max()) if len(finite) else 1.0)
    mesh = None
    for ax, (a, b) in zip(axes, SLICES, strict=True):
        grid = slices[(a, b)]
        c, d = (p for p in PARAMETERS if p not in (a, b))
        ax.set_facecolor(NO_VALUE)
        mesh = ax.pcolormesh(grid.columns, grid.index, np.ma.masked_invalid(grid.to_numpy()), shading="nearest",
                             cmap=cmap, vmin=lo, vmax=max(hi, lo + 1e-9))
        values = grid.to_numpy()
        if level is not None and min(values.shape) > 1 and np.nanmin(values) < level < np.nanmax(values):
            ax.contour(grid.columns, grid.index, np.ma.masked_invalid(values), levels=[level], colors="red",
                       linewidths=1.5)
        _mark_clusters(ax, clustered, a, b, size=40)
        _mark_paper(ax, a, b)
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
        ax.set_title(f"({a}, {b}): each pixel the max over ({c}, {d})", fontsize=10)
    fig.colorbar(mesh, ax=axes, label=label, shrink=0.9)
    handles = _legend_handles(clustered)
    if level is not None:
        handles.append(Line2D([], [], color="red", lw=1.5, label=level_label or f"{column} = {level:g}"))
    handles.append(Patch(facecolor=NO_VALUE, edgecolor="0.5", label="no value (degenerate or NaN)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=9)
    fig.suptitle(f"{label} over the design space: thigh pulley (x_h, y_h) and shank pulley (x_k, y_k)")
    return save(fig, path)


def energy_histogram(path: Path, outcomes: pd.DataFrame) -> Path:
    sim = outcomes[outcomes["category"] != "degenerate_geometry"]
    fig = Figure(figsize=(12, 4))
    axes = fig.subplots(1, 2)
    axes[0].hist(sim["energy_excess"] * 1e3, bins=100, color="tab:blue")
    axes[0].axvline(0, color="k", lw=1)
    axes[0].set_xlabel("energy excess at lift-off [mJ] (> 0: energy from nowhere)")
    axes[0].set_ylabel("designs")
    rel = sim["energy_excess"] / sim["wire_work"].where(sim["wire_work"] > 0)
    axes[1].hist(rel.dropna() * 100, bins=100, color="tab:orange")
    axes[1].axvline(0, color="k", lw=1)
    axes[1].set_xlabel("energy excess / wire work [%]")
    fig.suptitle("Energy audit over the grid: gain + PD springs - T x shortening")
    return save(fig, path)


def loci_plot(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, loci: dict[int, dict]) -> Path:
    """The Eq. (4) loci for each cluster's K over the clusters' solutions."""
    data = solutions.merge(labels, on="design_id") if len(solutions) else None
    fig = Figure(figsize=(12, 5))
    axes = fig.subplots(1, 2)
    for label, locus in loci.items():
        colour = cluster_colour(label)
        if data is not None:
            group = data[data["cluster"] == label]
            axes[0].scatter(group["x_h"], group["y_h"], s=8, color=colour, alpha=0.5)
            axes[1].scatter(group["x_k"], group["y_k"], s=8, color=colour, alpha=0.5, label=f"cluster {label}")
        for seg in locus["p2a"]:
            axes[1].plot(seg[:, 0], seg[:, 1], color=colour, lw=1.5)
        for point in locus["p1a"]:
            axes[0].scatter(point[0], point[1], marker="x", s=80, color=colour)
    axes[0].set(xlabel="x_h [mm]", ylabel="y_h [mm]", xlim=(-5, 35), ylim=(-130, -90),
                title="P1a meeting rows 1-2 of Eq. (4) (x) given the cluster's mean P2a")
    axes[1].set(xlabel="x_k [mm]", ylabel="y_k [mm]", xlim=(-20, 20), ylim=(-245, -200),
                title="P2a locus meeting row 3 for the cluster's K (lines)")
    if data is not None and len(data):
        axes[1].legend(fontsize=8)
    return save(fig, path)
