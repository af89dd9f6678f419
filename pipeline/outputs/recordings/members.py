"""One Rerun recording of several ensemble members of one design side by side, so a user sees why some
runs land and some fall (docs/recordings.md lists its entities). Member i's whole jump (`jump.log_scene`)
sits in its own cell of a grid of origins, `world/member_<i>`, labelled with its member number, its links in
shades of its outcome's colour, its parameters (how its run differs from the nominal one) on hover and in
`info/members`."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

from pipeline.config import DesignConfig
from pipeline.model.robot import MM
from pipeline.outputs.palette import CATEGORY_COLOR_NAMES, CATEGORY_COLORS, shades
from pipeline.outputs.recordings.jump import FRAME_MARGIN, JumpScene, jump_scene, log_scene, side_eye
from pipeline.outputs.recordings.stream import scalars, series_style, write_recording
from pipeline.sim.jumper import Trajectory
from pipeline.sim.outcome import Outcome
from pipeline.sim.spec import RunSpec

COLUMNS_PER_ROW = 3  # members per row of the grid of origins


@dataclass(frozen=True)
class Member:
    """One recorded ensemble member: its index in the Sobol sequence, its run and what came of it."""

    index: int
    spec: RunSpec
    outcome: Outcome
    traj: Trajectory
    margin: float  # [mm] landing margin (`pipeline.sim.rules.landing_margin`), NaN without a landing
    parameters: dict[str, Any]  # its row of `info/members`: member, outcome, ... and how its run differs


def _table(rows: Sequence[dict]) -> str:
    cols = list(rows[0])
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(f"{r[c]:g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |"
              for r in rows]
    return "\n".join(lines)


def members_markdown(rows: Sequence[dict], design: DesignConfig, label: str) -> str:
    d = design
    return "\n".join([f"# {label}: design ({d.x_h:g}, {d.y_h:g}, {d.x_k:g}, {d.y_k:g}) mm", "",
                      "Each member: the same design, its own perturbation (offsets in mm from the nominal "
                      "pulleys and wire ends P0a, P3a).", "", _table(rows)])


def member_label(m: Member) -> str:
    """The text over a member's cell: its number (the members table's `member`) and outcome."""
    return f"member {m.index}: {m.outcome.category}"


def members_key(outcomes: Sequence[str], threshold_mm: float) -> str:
    colours = ", ".join(f"**{CATEGORY_COLOR_NAMES.get(c, c)}** {c}" for c in dict.fromkeys(outcomes))
    return "\n".join([
        "# Key", "",
        f"One cell per member, {COLUMNS_PER_ROW} per row, each labelled top left with its member number (the "
        f"members table's `member`) and outcome, with its own ground and the {threshold_mm:g} mm threshold line. "
        "Side view along the depth axis; hover a link for the member's parameters.", "",
        f"Links coloured by the member's outcome: {colours}, each link its own shade (trunk darkest, then thigh, "
        "shank, foot lightest). Wire orange while it pulls, black dot the CoM, "
        "green dots the foot on the ground, red dot a body touching the ground (a fall).", "",
        "Plot: each member's jump height so far, min(max heel, max toe) [mm], in its outcome's colour."])


def cell_origins(scenes: Sequence[JumpScene]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """((k, 3) world origin of each member's cell [m], lo, hi of the whole grid in (x, z)): cells as wide
    and high as the largest member frame, so none overlaps another."""
    lo = np.min([s.lo for s in scenes], axis=0)
    hi = np.max([s.hi for s in scenes], axis=0)
    width, height = hi - lo + FRAME_MARGIN
    origins = np.array([((i % COLUMNS_PER_ROW) * width, 0.0, -(i // COLUMNS_PER_ROW) * height)
                        for i in range(len(scenes))])
    columns, rows = min(len(scenes), COLUMNS_PER_ROW), -(-len(scenes) // COLUMNS_PER_ROW)
    return (origins, np.array([lo[0], lo[1] - (rows - 1) * height]),
            np.array([hi[0] + (columns - 1) * width, hi[1]]))


def members_blueprint(eye: rrb.EyeControls3D) -> rrb.Blueprint:
    """Opens at the end of the runs, where each member's outcome shows; the plot's legend is its title."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="world", name="ensemble members, side view [m]", eye_controls=eye),
                         rrb.TextDocumentView(origin="info/members", name="members"), row_shares=[3, 2]),
            rrb.Vertical(rrb.TimeSeriesView(origin="plots/height", plot_legend=rrb.PlotLegend(visible=False),
                                            name="jump height so far [mm]: each member in its outcome's colour, "
                                                 "threshold (red)"),
                         rrb.TextDocumentView(origin="info/key", name="key"), row_shares=[3, 2]),
            column_shares=[3, 2]),
        rrb.TimePanel(state="collapsed"), rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"))


def write_members_recording(path: Path, members: Sequence[Member], design: DesignConfig, nominal: RunSpec,
                            label: str) -> Path:
    """Write the side-by-side recording of `members` (entities: module docstring) atomically to `path`."""
    if not members:
        raise ValueError("no members to record")
    scenes = [jump_scene(m.spec.robot, m.spec.wire(), m.traj) for m in members]
    origins, lo, hi = cell_origins(scenes)
    rows = [m.parameters for m in members]
    threshold_mm = nominal.limits.height_threshold / MM

    def fill(rec: rr.RecordingStream) -> None:
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("plots/height/threshold", rr.SeriesLines(colors=[(200, 60, 60)], names=["threshold"]), static=True)
        end = max(float(s.t[-1]) for s in scenes)
        scalars(rec, "plots/height/threshold", np.array([0.0, end]), np.full(2, float(threshold_mm)))
        for i, (m, scene, origin, row) in enumerate(zip(members, scenes, origins, rows, strict=True)):
            root = f"world/member_{i}"
            color = CATEGORY_COLORS.get(m.outcome.category, (120, 120, 120))
            rec.log(root, rr.Transform3D(translation=origin), static=True)
            hover = "; ".join(f"{k} {v}" for k, v in row.items())
            log_scene(rec, root, scene, threshold_mm, link_colors=shades(color), link_label=hover)
            rec.log(f"{root}/label", rr.Points3D([(float(scene.lo[0]), scene.front, float(scene.hi[1]))], radii=[0.0],
                                                 colors=[color], labels=[member_label(m)], show_labels=True),
                    static=True)
            entity = f"plots/height/member_{i}"
            series_style(rec, entity, [f"member {m.index} ({m.outcome.category})"], [color])
            so_far = np.minimum(np.maximum.accumulate(scene.geo.heel[:, 1]),
                                np.maximum.accumulate(scene.geo.toe[:, 1])) / MM
            scalars(rec, entity, scene.t, so_far)
        rec.log("info/members", rr.TextDocument(members_markdown(rows, design, label),
                                                media_type=rr.MediaType.MARKDOWN), static=True)
        rec.log("info/key", rr.TextDocument(members_key([m.outcome.category for m in members], threshold_mm),
                                            media_type=rr.MediaType.MARKDOWN), static=True)

    d = design
    recording_id = str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/members/{d.x_h!r}/{d.y_h!r}/{d.x_k!r}/{d.y_k!r}/"
                                  + "/".join(str(m.index) for m in members) + f"/{label}"))
    name = f"{len(members)} ensemble members of ({d.x_h:g}, {d.y_h:g}, {d.x_k:g}, {d.y_k:g}) mm"
    return write_recording(path, recording_id, name, members_blueprint(side_eye(lo, hi)), fill)


def members_table(members: Sequence[Member], design_id: int, recording: str) -> pd.DataFrame:
    """One row per recorded member (the report lists them)."""
    return pd.DataFrame([{"design_id": design_id, **m.parameters, "recording": recording}
                         for m in members])
