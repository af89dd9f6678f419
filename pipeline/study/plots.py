"""PNG figures of the report (matplotlib, Agg). Each function writes one file atomically."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pipeline.model.design import PARAMETERS  # noqa: E402
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS  # noqa: E402
from pipeline.study.cache import atomic_write  # noqa: E402


def _save(fig, path: Path) -> Path:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png"))
    plt.close(fig)
    return path


def pairwise_scatter(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, bounds: dict) -> Path:
    """Successes in every pair of the four parameters, coloured by cluster; paper means as stars."""
    data = solutions.merge(labels, on="design_id") if len(solutions) else solutions.assign(cluster=[])
    fig, axes = plt.subplots(2, 3, figsize=(13, 8))
    for ax, (a, b) in zip(axes.ravel(), combinations(PARAMETERS, 2), strict=True):
        if len(data):
            sc = ax.scatter(data[a], data[b], c=data["cluster"], cmap="tab10", s=10, vmin=1, vmax=10)
        for k, mean in PAPER_MEANS.items():
            ax.scatter(mean[PARAMETERS.index(a)], mean[PARAMETERS.index(b)], marker="*", s=180,
                       edgecolor="k", facecolor="gold", zorder=5)
            ax.annotate(f"P{k}", (mean[PARAMETERS.index(a)], mean[PARAMETERS.index(b)]), fontsize=8)
        ax.set_xlim(*bounds[a])
        ax.set_ylim(*bounds[b])
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
    if len(data):
        fig.colorbar(sc, ax=axes, label="our cluster")
    fig.suptitle(f"{len(data)} successes (dots, by cluster); paper's Table 2 means (stars P1-P4)")
    return _save(fig, path)


def height_map(path: Path, outcomes: pd.DataFrame, threshold: float) -> Path:
    """Jump height over the grid: max over (x_k, y_k) for each (x_h, y_h), and vice versa."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    sim = outcomes[outcomes["category"] != "degenerate_geometry"]
    for ax, (a, b), (c, d) in zip(axes, [("x_h", "y_h"), ("x_k", "y_k")], [("x_k", "y_k"), ("x_h", "y_h")],
                                  strict=True):
        pivot = sim.groupby([b, a])["height"].max().unstack()
        mesh = ax.pcolormesh(pivot.columns, pivot.index, pivot.to_numpy(), shading="nearest", cmap="viridis")
        ok = sim[sim["category"] == "success"].groupby([b, a]).size().unstack()
        if ok is not None and len(ok):
            yy, xx = np.meshgrid(ok.index, ok.columns, indexing="ij")
            mask = ok.to_numpy() > 0
            ax.scatter(xx[mask], yy[mask], s=6, c="red", label="has a success")
            ax.legend(loc="lower right", fontsize=8)
        fig.colorbar(mesh, ax=ax, label=f"max jump height over {c}, {d} [mm]")
        ax.set_xlabel(f"{a} [mm]")
        ax.set_ylabel(f"{b} [mm]")
    fig.suptitle(f"Jump height min(max heel, max toe); threshold {threshold:g} mm")
    return _save(fig, path)


def energy_histogram(path: Path, outcomes: pd.DataFrame) -> Path:
    sim = outcomes[outcomes["category"] != "degenerate_geometry"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    axes[0].hist(sim["energy_excess"] * 1e3, bins=100, color="tab:blue")
    axes[0].axvline(0, color="k", lw=1)
    axes[0].set_xlabel("energy excess at lift-off [mJ] (> 0: energy from nowhere)")
    axes[0].set_ylabel("designs")
    rel = sim["energy_excess"] / sim["wire_work"].where(sim["wire_work"] > 0)
    axes[1].hist(rel.dropna() * 100, bins=100, color="tab:orange")
    axes[1].axvline(0, color="k", lw=1)
    axes[1].set_xlabel("energy excess / wire work [%]")
    fig.suptitle("Energy audit over the grid: gain + PD springs - T x shortening")
    return _save(fig, path)


def loci_plot(path: Path, solutions: pd.DataFrame, labels: pd.DataFrame, loci: dict[int, dict]) -> Path:
    """The Eq. (4) loci for each cluster's K over the clusters' solutions."""
    data = solutions.merge(labels, on="design_id") if len(solutions) else None
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    cmap = plt.get_cmap("tab10")
    for label, locus in loci.items():
        colour = cmap((label - 1) % 10)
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
    return _save(fig, path)
