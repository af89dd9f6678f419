"""A stick-figure filmstrip of one jump as a PNG (matplotlib `Figure`, no pyplot state).

`filmstrip_png` draws the states at the jump's events (`pipeline.outputs.events`: crouch, lift-off,
apex, touch-down, settled or fallen) side by side at one scale, each titled with its event and time:
each link's Table 1 box(es) in the sagittal plane (x forward, z up, mm), the wire P0a-P1a-P2a-P3a (orange
while it pulls, grey once slack), the pulleys, the CoM, heel and toe, the ground and the height threshold.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from pipeline.model.robot import LINKS, MM, Placement, Robot
from pipeline.model.tendon import Wire
from pipeline.outputs.events import Event, jump_events
from pipeline.outputs.figures.canvas import save
from pipeline.outputs.palette import LINK_COLORS, SLACK, TAUT, unit
from pipeline.sim.jumper import Trajectory
from pipeline.sim.outcome import Outcome


def _boxes_world(robot: Robot, place: Placement) -> list[tuple[str, np.ndarray]]:
    """(link name, 4 x 2 corners [mm]) of every box of every link at one placed state."""
    corners, link_of = robot.corners(place)
    return [(LINKS[link_of[b]], np.column_stack([corners[0, b:b + 4].real, corners[0, b:b + 4].imag]) / MM)
            for b in range(0, len(link_of), 4)]


def film_frames(events: list[Event]) -> list[tuple[int, str]]:
    """(state row, title) per frame: one frame per state, the names of events sharing it joined."""
    frames: dict[int, list[str]] = {}
    for event in events:
        frames.setdefault(event.row, []).append(event.label)
    return [(row, " / ".join(labels)) for row, labels in frames.items()]


def filmstrip_png(path: Path, robot: Robot, wire: Wire, traj: Trajectory, outcome: Outcome, title: str,
                  threshold_mm: float | None = None) -> Path:
    """Write the filmstrip of `traj` and its `outcome` (from `simulate(..., record=True)` with this robot
    and wire) to `path` atomically and return `path`."""
    if len(traj.t) == 0:
        raise ValueError("empty trajectory: nothing to draw")
    times, states, taut = traj.states()
    placed = robot.place(np.asarray(states, dtype=float))
    frames = film_frames(jump_events(times, robot.coms(placed).imag, outcome))
    drawn = []
    for r, name in frames:
        place = robot.place(np.asarray(states[r], dtype=float)[None])
        pts, heel, toe, com = (np.column_stack([z.real, z.imag]).reshape(-1, 2) / MM for z in (
            wire.world_points(place)[0], robot.points(place, 3, robot.heel)[0], robot.points(place, 3, robot.toe)[0],
            robot.coms(place)))
        drawn.append((r, name, _boxes_world(robot, place), pts, heel[0], toe[0], com[0]))
    every = np.concatenate([c for _, _, boxes, pts, *_ in drawn for c in [pts, *(c for _, c in boxes)]])
    x_lo, x_hi = every[:, 0].min() - 25, every[:, 0].max() + 25
    z_hi = max(every[:, 1].max(), threshold_mm or 0.0) + 25
    z_lo = min(every[:, 1].min(), 0.0) - 25

    cols = len(drawn)
    fig = Figure(figsize=(max(2.4 * cols, 4.0), 2.4 * (z_hi - z_lo) / (x_hi - x_lo) + 1.0), dpi=110,
                 layout="constrained")
    axes = fig.subplots(1, cols, sharey=True, squeeze=False)[0]
    for ax, (r, name, boxes, pts, heel, toe, com) in zip(axes, drawn, strict=True):
        ax.axhline(0.0, color="#6b5a48", lw=1.5, zorder=0)
        ax.axhspan(z_lo, 0.0, color="#e8e0d6", zorder=-1)
        if threshold_mm is not None:
            ax.axhline(threshold_mm, color="#c83c3c", lw=0.8, ls="--", zorder=1)
        for link, corners in boxes:
            ax.add_patch(Polygon(corners, closed=True, facecolor=unit(LINK_COLORS[link]), edgecolor="k", lw=0.6,
                                 alpha=0.85, zorder=2))
        ax.plot(pts[:, 0], pts[:, 1], "-", color=unit(TAUT if taut[r] else SLACK), lw=1.6, zorder=3)
        ax.plot(pts[:, 0], pts[:, 1], "o", color="k", ms=2.5, zorder=4)
        ax.plot(*com, "o", color="k", ms=5, mfc="w", mew=1.2, zorder=5)
        ax.plot(*heel, "v", color="#b05000", ms=3.5, zorder=4)
        ax.plot(*toe, "v", color="#0050b0", ms=3.5, zorder=4)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(z_lo, z_hi)
        ax.set_aspect("equal")
        ax.set_title(f"{name}\nt = {times[r] * 1e3:.0f} ms", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_xlabel("x [mm]", fontsize=7)
    axes[0].set_ylabel("z [mm]", fontsize=7)
    fig.suptitle(title, fontsize=9)
    threshold = "" if threshold_mm is None else f";  dashed red: the {threshold_mm:g} mm threshold"
    fig.supxlabel("wire P0a-P1a-P2a-P3a: orange = pulling, grey = slack;  small dots: wire points;  ringed dot: "
                  f"CoM;  triangles: heel (brown), toe (blue){threshold}", fontsize=7)
    return save(fig, path)
