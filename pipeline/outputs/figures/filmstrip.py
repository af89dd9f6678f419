"""A stick-figure filmstrip of one jump as a PNG (matplotlib, Agg canvas; no pyplot state).

`filmstrip_png` draws `frames` evenly spaced states of a recorded Trajectory side by side, from the
crouch to the state after the last step (`Trajectory.states`), all at the same scale:
each link's Table 1 box(es) as an outline in the sagittal plane (x forward, z up, mm), the wire
P0a-P1a-P2a-P3a (orange while it pulls, grey once slack), the pulleys as dots, heel and toe as small
markers, the ground line, and the simulated time of each frame.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from pipeline.model.robot import LINKS, MM, Placement, Robot
from pipeline.model.tendon import Wire
from pipeline.sim.jumper import Trajectory

LINK_COLORS = {"trunk": "#5a6ea0", "thigh": "#4696c8", "shank": "#46b4a0", "foot": "#c8aa3c"}
TAUT, SLACK = "#ff7814", "#969696"


def _boxes_world(robot: Robot, place: Placement) -> list[tuple[str, np.ndarray]]:
    """(link name, 4 x 2 corners [mm]) of every box of every link at one placed state."""
    corners, link_of = robot.corners(place)
    return [(LINKS[link_of[b]], np.column_stack([corners[0, b:b + 4].real, corners[0, b:b + 4].imag]) / MM)
            for b in range(0, len(link_of), 4)]


def frame_indices(n: int, frames: int) -> np.ndarray:
    """`frames` evenly spaced row indices from the first to the last of n (fewer if n is smaller)."""
    return np.unique(np.linspace(0, n - 1, max(1, min(frames, n))).round().astype(int))


def filmstrip_png(path: Path, robot: Robot, wire: Wire, traj: Trajectory, title: str, frames: int = 8) -> Path:
    """Write the filmstrip of `traj` (from `simulate(..., record=True)` with this robot and wire) to
    `path` atomically (`<path>.tmp`, then rename) and return `path`."""
    path = Path(path)
    if len(traj.t) == 0:
        raise ValueError("empty trajectory: nothing to draw")
    times, states, taut = traj.states()
    rows = frame_indices(len(times), frames)
    drawn = []
    for r in rows:
        place = robot.place(np.asarray(states[r], dtype=float)[None])
        pts, heel, toe = (np.column_stack([z.real, z.imag]).reshape(-1, 2) / MM for z in (
            wire.world_points(place)[0], robot.points(place, 3, robot.heel)[0], robot.points(place, 3, robot.toe)[0]))
        drawn.append((r, _boxes_world(robot, place), pts, heel[0], toe[0]))
    every = np.concatenate([c for _, boxes, *_ in drawn for _, c in boxes] + [pts for _, _, pts, _, _ in drawn])
    x_lo, x_hi = every[:, 0].min() - 25, every[:, 0].max() + 25
    z_lo, z_hi = min(every[:, 1].min(), 0.0) - 25, every[:, 1].max() + 25

    cols = len(drawn)
    fig = Figure(figsize=(max(2.2 * cols, 4.0), 2.2 * (z_hi - z_lo) / (x_hi - x_lo) + 0.9), dpi=110)
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, cols, sharey=True, squeeze=False)[0]
    for ax, (r, boxes, pts, heel, toe) in zip(axes, drawn, strict=True):
        ax.axhline(0.0, color="#6b5a48", lw=1.5, zorder=0)
        ax.axhspan(z_lo, 0.0, color="#e8e0d6", zorder=-1)
        for name, corners in boxes:
            ax.add_patch(Polygon(corners, closed=True, facecolor=LINK_COLORS[name], edgecolor="k", lw=0.6,
                                 alpha=0.85, zorder=2))
        ax.plot(pts[:, 0], pts[:, 1], "-", color=TAUT if taut[r] else SLACK, lw=1.6, zorder=3)
        ax.plot(pts[:, 0], pts[:, 1], "o", color="k", ms=2.5, zorder=4)
        ax.plot(*heel, "v", color="#b05000", ms=3.5, zorder=4)
        ax.plot(*toe, "v", color="#0050b0", ms=3.5, zorder=4)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(z_lo, z_hi)
        ax.set_aspect("equal")
        ax.set_title(f"t = {times[r] * 1e3:.0f} ms", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_xlabel("x [mm]", fontsize=7)
    axes[0].set_ylabel("z [mm]", fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.text(0.5, 0.01, "wire P0a-P1a-P2a-P3a: orange = pulling, grey = slack;  dots: wire points;  "
             "triangles: heel (brown), toe (blue)", ha="center", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    fig.savefig(tmp, format="png")
    os.replace(tmp, path)
    return path
