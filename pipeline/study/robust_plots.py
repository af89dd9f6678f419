"""Figures and the Rerun overview of the robust stage (issue 13): p_success over the design space."""

from __future__ import annotations

import hashlib
import uuid
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import rerun as rr  # noqa: E402
import rerun.blueprint as rrb  # noqa: E402

from pipeline.model.design import PARAMETERS  # noqa: E402
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS  # noqa: E402
from pipeline.study.cache import atomic_write  # noqa: E402
from pipeline.study.replay import _write  # noqa: E402


def _save(fig, path: Path) -> Path:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png"))
    plt.close(fig)
    return path


def p_success_map(path: Path, table: pd.DataFrame, outcomes: pd.DataFrame, bounds: dict, p_min: float) -> Path:
    """Two readable projections: for each (x_h, y_h) the best p_success over (x_k, y_k), and vice versa;
    designs not entering the ensemble count as 0; robust designs ringed; the paper's means as stars."""
    full = outcomes[["design_id", *PARAMETERS]].merge(table[["design_id", "p_success", "p_low"]], on="design_id",
                                                      how="left").fillna({"p_success": 0.0, "p_low": 0.0})
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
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
    return _save(fig, path)


def tolerance_plot(path: Path, tolerance: pd.DataFrame, p_min: float) -> Path:
    """p_success (and its 95 % interval) against the pulley tolerance rho, one line per design."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (design_id, label), curve in tolerance.groupby(["design_id", "label"], sort=False):
        curve = curve.sort_values("rho")
        line, = ax.plot(curve["rho"], curve["p_success"], marker="o", label=f"{label} (design {design_id})")
        ax.fill_between(curve["rho"], curve["p_low"], curve["p_high"], color=line.get_color(), alpha=0.15)
    ax.axhline(p_min, color="k", ls="--", lw=1, label=f"p_min {p_min:g}")
    ax.set_xlabel("pulley tolerance rho [mm] (+- per coordinate)")
    ax.set_ylabel("p_success")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _colour(p: np.ndarray) -> np.ndarray:
    rgba = plt.get_cmap("magma")(np.clip(p, 0, 1))
    return (rgba[:, :3] * 255).astype(np.uint8)


def write_robust_overview(path: Path, table: pd.DataFrame, paper_means: dict) -> Path:
    """Rerun overview of the ensemble's designs at (x_h, y_h, x_k), one y_k per time step, coloured by
    p_success (magma: black 0 ... yellow 1); robust ones larger."""
    y_values = np.sort(table["y_k"].unique()) if len(table) else np.array([])
    index = np.searchsorted(y_values, table["y_k"].to_numpy())
    pos = table[["x_h", "y_h", "x_k"]].to_numpy(dtype=float)
    colours = _colour(table["p_success"].to_numpy(dtype=float))
    radius = np.where(table["p_low"].to_numpy(dtype=float) > 0, 5.0, 2.5)

    def fill(rec: rr.RecordingStream) -> None:
        for i, y in enumerate(y_values):
            rec.set_time("y_k_index", sequence=i)
            here = index == i
            rec.log("designs/p_success", rr.Points3D(pos[here], colors=colours[here],
                                                     radii=rr.Radius.ui_points(radius[here].tolist()),
                                                     labels=[f"p {p:.2f}" for p in table["p_success"][here]]))
            rec.log("info/y_k", rr.TextDocument(f"**y_k = {y:g} mm**: {int(here.sum())} designs in the ensemble; "
                                                f"best p_success {table['p_success'][here].max():.2f}",
                                                media_type=rr.MediaType.MARKDOWN))
        for k, mean in sorted(paper_means.items()):
            rec.log(f"paper/cluster_{k}", rr.Points3D([tuple(float(v) for v in mean[:3])],
                                                     radii=rr.Radius.ui_points([8.0]), colors=[(0, 160, 255)],
                                                     labels=[f"paper cluster {k} (y_k {mean[3]:g} mm)"],
                                                     show_labels=True), static=True)

    blueprint = rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(origin="/", contents=["designs/**", "paper/**"], name="p_success at the selected y_k"),
        rrb.TextDocumentView(origin="info", name="y_k slice"), column_shares=[3, 1]))
    digest = hashlib.sha256(pd.util.hash_pandas_object(table[["design_id", "p_success"]], index=False)
                            .to_numpy().tobytes()).hexdigest() if len(table) else "empty"
    return _write(path, str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/robust_overview/{digest}")),
                  f"jumpwire robust overview: {len(table)} designs", blueprint, fill)
