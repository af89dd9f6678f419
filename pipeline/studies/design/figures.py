"""Section 4's loci: the designs whose toe force is vertical for K, drawn in the thigh pulley's (x_h, y_h)
and the shank pulley's (x_k, y_k) plane over the region where pulleys may go, with the designs to compare."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from pipeline.outputs.figures.canvas import save

PLANES = (("x_h", "y_h", "thigh pulley P1a"), ("x_k", "y_k", "shank pulley P2a"))
Region = tuple[tuple[float, float], tuple[float, float]]  # ((x_lo, x_hi), (y_lo, y_hi)) in one plane [mm]


@dataclass(frozen=True)
class LociPanel:
    """One row of the loci figure: one crouch's designs with a vertical toe force and the designs beside them."""

    label: str
    loci: dict[float, np.ndarray]  # K -> (m x 4) designs x_h, y_h, x_k, y_k [mm]
    region: tuple[Region, Region]  # where pulleys may go, per plane
    pulleys: tuple[Region, Region] | None = None  # the robot's own pulley regions (dashed)
    points: pd.DataFrame = field(default_factory=pd.DataFrame)  # x_h..y_k and `kind` (one legend entry each)


def loci_figure(path: Path, rows: Sequence[LociPanel], title: str) -> Path:
    """One row of panels per crouch: the loci per K over the region, the other designs as markers."""
    fig = Figure(figsize=(12, 4.6 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), 2, squeeze=False)
    markers = {"candidate": ("o", "tab:blue"), "success": (".", "tab:green"), "as high, failed": (".", "tab:orange"),
               "grid's best": ("*", "gold")}
    for row, entry in zip(axes, rows, strict=True):
        ks = sorted(entry.loci)
        colours = colormaps["viridis"](np.linspace(0, 1, max(len(ks), 2)))
        for plane, (ax, (a, b, name)) in enumerate(zip(row, PLANES, strict=True)):
            (x0, x1), (y0, y1) = entry.region[plane]
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="0.93", edgecolor="0.5", zorder=0,
                                   label="where pulleys may go"))
            if entry.pulleys is not None:
                (px0, px1), (py0, py1) = entry.pulleys[plane]
                ax.add_patch(Rectangle((px0, py0), px1 - px0, py1 - py0, fill=False, ls="--", edgecolor="0.3",
                                       zorder=1, label="the robot's pulley regions"))
            for k, colour in zip(ks, colours, strict=False):
                points = entry.loci[k]
                if len(points):
                    i, j = (0, 1) if plane == 0 else (2, 3)
                    ax.plot(points[:, i], points[:, j], ".", ms=1.5, color=colour, label=f"vertical force, K {k:g}")
            table = entry.points
            for kind, group in table.groupby("kind", sort=False) if len(table) else []:
                marker, colour = markers.get(kind, ("x", "k"))
                ax.scatter(group[a], group[b], marker=marker, s=90 if marker == "*" else 25, color=colour,
                           edgecolor="k" if marker in "*o" else None, linewidth=0.5, zorder=5, label=kind)
            pad_x, pad_y = 0.1 * (x1 - x0), 0.1 * (y1 - y0)
            ax.set_xlim(x0 - pad_x, x1 + pad_x)
            ax.set_ylim(y0 - pad_y, y1 + pad_y)
            ax.set_aspect("equal")
            ax.set(xlabel=f"{a} [mm]", ylabel=f"{b} [mm]", title=f"{entry.label}: {name}")
        handles, labels = row[1].get_legend_handles_labels()
        unique = dict(zip(labels, handles, strict=True))
        row[1].legend(unique.values(), unique.keys(), loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8,
                      markerscale=3)
    fig.suptitle(title)
    return save(fig, path)

