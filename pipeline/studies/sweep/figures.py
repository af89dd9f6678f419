"""PNG figures of the report (matplotlib, Agg). Each function writes one file atomically."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.outputs.figures.canvas import save
from pipeline.outputs.palette import PAPER_MEAN, cluster_color, unit

SLICES = (("x_h", "y_h"), ("x_k", "y_k"))  # the thigh pulley's plane, then the shank pulley's
PAPER_STYLE = {"marker": "*", "s": 220, "edgecolor": "k", "facecolor": unit(PAPER_MEAN), "linewidth": 0.8,
               "zorder": 6}
LABEL_BOX = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85}
NO_VALUE = "0.85"  # axes background: cells without a finite value (degenerate or NaN) show through


def cluster_colour(label: int) -> tuple[float, float, float]:
    """Cluster `label`'s palette colour in matplotlib's form: a cluster reads the same in every figure and
    recording."""
    return unit(cluster_color(label))


def _with_clusters(solutions: pd.DataFrame, labels: pd.DataFrame | None) -> pd.DataFrame:
    """Successes with their `cluster` column (labels matched on design_id); empty inputs stay empty."""
    if labels is None or solutions.empty or labels.empty:
        return solutions.iloc[0:0].assign(cluster=pd.Series(dtype="int64"))
    return solutions.drop(columns="cluster", errors="ignore").merge(labels[["design_id", "cluster"]], on="design_id")


def mark_paper(ax, a: str, b: str, named: bool = True, means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> None:
    """The paper's Table 2 means (`means`: placed on the robot's links, `Robot.paper_means`) as stars, each
    named beside (not on) its star, in black on a white box that reads on any background; `named=False`:
    smaller stars only, for axes where the box is small."""
    for k, mean in means.items():
        x, y = mean[PARAMETERS.index(a)], mean[PARAMETERS.index(b)]
        ax.scatter(x, y, **(PAPER_STYLE if named else {**PAPER_STYLE, "s": 70}))
        if named:
            ax.annotate(f"P{k}", (x, y), xytext=(7, 5), textcoords="offset points", fontsize=8, weight="bold",
                        color="black", bbox=LABEL_BOX, zorder=7)


def _mark_clusters(ax, clustered: pd.DataFrame, a: str, b: str, size: float) -> None:
    for label, group in clustered.groupby("cluster"):
        ax.scatter(group[a], group[b], s=size, color=cluster_colour(label), edgecolor="k", linewidth=0.4, zorder=5)


PAPER_HANDLE = Line2D([], [], ls="", marker="*", markersize=13, markerfacecolor=unit(PAPER_MEAN), markeredgecolor="k",
                      label="paper's Table 2 means (P1-P4)")


def _legend_handles(clustered: pd.DataFrame) -> list:
    """A discrete legend: the paper's means, then one entry per cluster of ours with its size."""
    handles = [PAPER_HANDLE]
    sizes = clustered["cluster"].value_counts().sort_index()
    handles += [Line2D([], [], ls="", marker="o", markersize=6, markerfacecolor=cluster_colour(k), markeredgecolor="k",
                       label=f"our cluster {k} ({n} design{'s' if n != 1 else ''})") for k, n in sizes.items()]
    if sizes.empty:
        handles.append(Line2D([], [], ls="", label="(no successes, no clusters of ours)"))
    return handles


def pairwise_scatter(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, bounds: dict,
                     means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Path:
    """Successes in every pair of the four parameters, coloured by cluster; paper means as stars."""
    data = _with_clusters(solutions, labels)
    fig = Figure(figsize=(13, 8), layout="constrained")
    axes = fig.subplots(2, 3)
    for ax, (a, b) in zip(axes.ravel(), combinations(PARAMETERS, 2), strict=True):
        _mark_clusters(ax, data, a, b, size=14)
        mark_paper(ax, a, b, means=means)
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
              vmin: float | None = None, vmax: float | None = None,
              means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Path:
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
        mark_paper(ax, a, b, means=means)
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


def _span(points: list[np.ndarray], margin: float = 0.06) -> tuple[tuple[float, float], tuple[float, float]]:
    """(x, y) limits holding every (n, 2) array of `points`, with `margin` of the span on each side."""
    every = np.concatenate([np.asarray(p, dtype=float).reshape(-1, 2) for p in points])
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = margin * np.maximum(hi - lo, 1.0)
    return (lo[0] - pad[0], hi[0] + pad[0]), (lo[1] - pad[1], hi[1] + pad[1])


def loci_figure(solutions: pd.DataFrame, labels: pd.DataFrame, loci: dict[int, dict], bounds: dict,
                means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Figure:
    """The Eq. (4) loci for each cluster's K beside the swept box and the clusters' successes: the P1a points
    (left) and the P2a rays (right), the axes framed on everything drawn however far from the box it lies."""
    data = _with_clusters(solutions, labels)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, (a, b), part in zip(axes, SLICES, ("p1a", "p2a"), strict=True):
        (a_lo, a_hi), (b_lo, b_hi) = bounds[a], bounds[b]
        ax.add_patch(Rectangle((a_lo, b_lo), a_hi - a_lo, b_hi - b_lo, fill=False, ls="--", ec="0.4", lw=1.0))
        drawn = [np.array([[a_lo, b_lo], [a_hi, b_hi]]), data[[a, b]].to_numpy(), *(
            np.array([m[PARAMETERS.index(a)], m[PARAMETERS.index(b)]]) for m in means.values())]
        handles = [Patch(fill=False, ls="--", ec="0.4", label="the swept box"), PAPER_HANDLE]
        for label, group in data.groupby("cluster"):
            ax.scatter(group[a], group[b], s=18, color=cluster_colour(label), edgecolor="k", linewidth=0.3, zorder=5)
        for label in sorted(set(loci) | set(data["cluster"].tolist())):
            colour, found = cluster_colour(label), loci.get(label, {}).get(part, [])
            n = int((data["cluster"] == label).sum())
            if label not in loci:
                what = "no locus (not a reported cluster)"
            elif part == "p1a":
                for point in found:
                    ax.scatter(point[0], point[1], marker="x", s=90, linewidths=2, color=colour, zorder=6)
                what = f"{len(found)} P1a solution{'s' if len(found) != 1 else ''} (x)" if found else "no P1a solution"
            else:
                for seg in found:
                    ax.plot(seg[:, 0], seg[:, 1], color=colour, lw=1.8, zorder=4)
                what = f"{len(found)} P2a ray{'s' if len(found) != 1 else ''} (lines)" if found else "no P2a ray"
            drawn += [np.asarray(p) for p in found]
            handles.append(Line2D([], [], ls="-" if part == "p2a" and found else "", marker="o", markersize=6,
                                  color=colour, markeredgecolor="k", label=f"cluster {label}: {n} successes, {what}"))
        if part == "p2a" and any(loci.get(k, {}).get("p2a") for k in loci):
            start = next(seg[0] for k in loci for seg in loci[k]["p2a"])
            ax.scatter(*start, marker="D", s=40, facecolor="white", edgecolor="k", zorder=7)
            handles.append(Line2D([], [], ls="", marker="D", markerfacecolor="white", markeredgecolor="k",
                                  label="P3a at the crouch: the rays' origin"))
        if not loci:
            ax.text(0.5, 0.5, "no clusters, no loci", transform=ax.transAxes, ha="center", va="center", color="0.4")
        mark_paper(ax, a, b, named=False, means=means)
        x_lim, y_lim = _span(drawn)
        ax.set(xlim=x_lim, ylim=y_lim, xlabel=f"{a} [mm]", ylabel=f"{b} [mm]")
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, ncol=1, frameon=False)
    axes[0].set_title("P1a meeting rows 1-2 of Eq. (4) given the cluster's mean P2a", fontsize=10)
    axes[1].set_title("P2a locus meeting row 3 for the cluster's mean K", fontsize=10)
    fig.suptitle("The static model's loci (Section 4) against the grid our successes come from")
    return fig


def loci_plot(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, loci: dict[int, dict], bounds: dict,
              means: Mapping[int, Sequence[float]] = PAPER_MEANS) -> Path:
    return save(loci_figure(solutions, labels, loci, bounds, means), path)


def locus_distance_figure(path: Path, analysed: pd.DataFrame, threshold_mm: float) -> Path:
    """How far each analysed design lies from the vertical-force designs of its own K, per group: the
    successes, the failures that jumped as high, and random failures (Section 4's claim: the first closest)."""
    fig = Figure(figsize=(8, 4.2), layout="constrained")
    ax = fig.subplots()
    groups = (("success", "successes", "tab:green"),
              ("as_high", f"failed, but above {threshold_mm:g} mm", "tab:orange"),
              ("failure", "other failures (sample)", "0.6"))
    data, names = [], []
    for group, name, _ in groups:
        d = analysed.loc[analysed["group"] == group, "locus_distance"]
        d = d[np.isfinite(d)]
        data.append(d.to_numpy() if len(d) else np.array([np.nan]))
        names.append(f"{name}\n(n = {len(d)})")
    # black medians: matplotlib's default median colour is the orange of the middle box
    parts = ax.boxplot(data, tick_labels=names, patch_artist=True, showfliers=False,
                       medianprops={"color": "black", "linewidth": 2})
    for patch, (_, _, colour) in zip(parts["boxes"], groups, strict=True):
        patch.set_facecolor(colour)
    ax.set(ylabel="distance to the designs of vertical toe force at the design's own K [mm]",
           title="Section 4: do successes lie on their K's locus?")
    return save(fig, path)
