"""Rerun recordings (.rrd): one per replayed jump, and one overview of a whole sweep.

Open either with `rerun file.rrd` (or `python -m pipeline.view` for the newest overview). Every file is
written to `<name>.rrd.tmp` first and renamed into place, so a reader never sees half a recording.
Whole trajectories are sent column-wise (`send_columns`), which keeps one jump under ~0.5 MB.

Jump recording (`write_jump_recording`), timeline `sim_time` (simulated seconds). Row k of the
trajectory is the state *before* step k, at t = k dt. 3D world in metres: x forward, z up, y the
out-of-plane depth (the robot moves in the x-z plane, y = 0 is its mid-plane).

- `world/ground`                 static thin box, top face at z = 0
- `world/threshold`              static line at the height threshold (200 mm), for reference
- `world/robot/{trunk,thigh,shank,foot}`
                                 each link's Table 1 box(es) (the trunk also carries the actuator box),
                                 `link.depth` deep; a Transform3D per frame places the link frame
                                 (origin at the Sigma0 origin for the trunk, at the proximal joint
                                 otherwise) with translation and rotation (about -y by psi + phi_k).
- `world/wire`                   line strip P0a-P1a-P2a-P3a; orange while the wire pulls (tension > 0),
                                 grey once it is slack
- `world/pulleys`                the four wire points, labelled P0a (actuator exit), P1a (thigh pulley),
                                 P2a (shank pulley), P3a (wire end on the foot)
- `world/com`                    the whole robot's centre of mass
- `world/contact/foot`           green points at the foot corners on the ground (within 1 mm) while the
                                 foot touches; empty in flight
- `world/contact/body`           red point at the lowest point of trunk/actuator/thigh/shank when any of
                                 them touches the ground (a fall)
- `plots/height/{heel,toe,com,threshold}`        [mm] above the ground, one row per simulated step
- `plots/joint_angles/{hip,knee,ankle,trunk}`    [deg] theta1..theta3 and the trunk's lean psi
- `plots/wire/tension`           [N] tension applied during the step
- `plots/wire/travel`            [mm] wire shortening from the crouch, (L0 - L) * 1000
- `plots/contact/{foot,body}`    0/1 contact flags as the engine reported them after each step (logged at
                                 t + dt, the time of the state they describe)
- `info/jump`                    markdown: design, settings, and `pipeline.outcome.describe(...)`

The 3D entities' rows after step k are at t = (k + 1) dt for the contact markers, t = k dt for the rest;
geometry is logged every `geometry_period` seconds of simulated time (1 ms by default = every step at the
default dt), the plots always at every step.

Overview recording (`write_overview_recording`), timeline `y_k_index` (sequence): every design is a
point at (x_h, y_h, x_k) in millimetres; y_k, the fourth coordinate, is the timeline: `y_k_index` = i
shows the designs with the i-th smallest y_k (scrub it; `info/y_k` names the value). Every entity
is logged at every index (empty where it has no design), so the latest-at view never shows a stale
slice. The blueprint has a second 3D view with an infinite visible time range that shows all y_k at once.

- `designs/<category>`           one entity per outcome category (`pipeline.outcome.CATEGORIES`), colour
                                 = category, so categories can be toggled
- `clusters/cluster_<c>`         the successes again, coloured by cluster label (when clusters are given)
- `paper/cluster_<i>`            static labelled markers at the paper's Table 2 cluster means
- `axes`                         static arrows along x_h, y_h, x_k
- `info/y_k`                     markdown per index: the y_k value and the count per category
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

from pipeline.config import DesignConfig
from pipeline.jump import Trajectory
from pipeline.outcome import CATEGORIES, Outcome, describe
from pipeline.robot import LINKS, MM, Robot
from pipeline.tendon import Wire

APP_ID = "jumpwire"
GEOMETRY_PERIOD = 1e-3  # [s] simulated time between logged 3D frames (OUR CHOICE: display only)
CONTACT_MARK = 1e-3  # [m] foot corners this close to the ground are drawn as contact points (display only)

LINK_COLORS = {
    "trunk": (90, 110, 160),
    "thigh": (70, 150, 200),
    "shank": (70, 180, 160),
    "foot": (200, 170, 60),
}
TAUT, SLACK = (255, 120, 20, 255), (150, 150, 150, 255)
CATEGORY_COLORS = {
    "degenerate_geometry": (60, 60, 60),
    "unstable": (220, 30, 30),
    "no_liftoff": (160, 160, 160),
    "too_low": (60, 110, 220),
    "fell": (240, 140, 30),
    "unfinished": (160, 80, 200),
    "success": (40, 180, 70),
}
CLUSTER_COLORS = [(230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180),
                  (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212), (0, 128, 128)]


# ----- helpers ------------------------------------------------------------------------------------
def _atomic_save(path: Path, fill) -> Path:
    """Create a fresh recording stream saving to `<path>.rrd.tmp`, let `fill(rec)` log into it,
    flush, and rename onto `path`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".rrd.tmp")
    return tmp, path


def _finish(rec: rr.RecordingStream, tmp: Path, path: Path) -> Path:
    rec.flush()
    rec.disconnect()
    os.replace(tmp, path)
    return path


def _quat_xz(angle: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of a counter-clockwise rotation by `angle` in the world x-z plane,
    i.e. about -y (x towards z)."""
    half = 0.5 * np.asarray(angle, dtype=float)
    zeros = np.zeros_like(half)
    return np.stack([zeros, -np.sin(half), zeros, np.cos(half)], axis=-1)


def _xz(points: np.ndarray) -> np.ndarray:
    """(..., 2) world (x, z) -> (..., 3) world (x, 0, z)."""
    points = np.asarray(points, dtype=float)
    return np.stack([points[..., 0], np.zeros(points.shape[:-1]), points[..., 1]], axis=-1)


def _corners(centre: tuple[float, float], sx: float, sy: float) -> list[tuple[float, float]]:
    cx, cy = centre
    return [(cx - sx / 2, cy - sy / 2), (cx + sx / 2, cy - sy / 2), (cx + sx / 2, cy + sy / 2),
            (cx - sx / 2, cy + sy / 2)]


def kinematics(robot: Robot, wire: Wire, qs: Sequence[Sequence[float]]) -> dict[str, np.ndarray]:
    """World geometry of states `qs` [m, rad]: link frames, wire points, heel, toe, CoM, the foot's
    box corners and the lowest point of the other links (trunk, actuator, thigh, shank)."""
    n = len(qs)
    link_origin = np.zeros((n, 4, 2))
    link_angle = np.zeros((n, 4))
    wire_pts = np.zeros((n, 4, 2))
    heel, toe, com = np.zeros((n, 2)), np.zeros((n, 2)), np.zeros((n, 2))
    foot_corners = np.zeros((n, 4, 2))
    body_low = np.zeros((n, 2))
    foot_box = robot.links[3].boxes[0]
    body_corners = [(k, c) for k in range(3) for box in robot.links[k].boxes for c in _corners(*box)]
    mass = robot.mass
    for i, q in enumerate(qs):
        q = tuple(float(v) for v in q)
        frames = robot.frames((q[3], q[4], q[5]))
        for k in range(4):
            link_origin[i, k] = robot.to_world(q, frames[k][0])
            link_angle[i, k] = q[2] + frames[k][1]
        wire_pts[i] = [robot.to_world(q, p) for p in wire.points(frames)]
        heel[i] = robot.to_world(q, robot.point(frames, 3, robot.heel))
        toe[i] = robot.to_world(q, robot.point(frames, 3, robot.toe))
        c = np.zeros(2)
        for k, link in enumerate(robot.links):
            c += link.mass * np.asarray(robot.to_world(q, robot.point(frames, k, link.com)))
        com[i] = c / mass
        foot_corners[i] = [robot.to_world(q, robot.point(frames, 3, p)) for p in _corners(*foot_box)]
        body = [robot.to_world(q, robot.point(frames, k, p)) for k, p in body_corners]
        body_low[i] = min(body, key=lambda w: w[1])
    return {"link_origin": link_origin, "link_angle": link_angle, "wire": wire_pts, "heel": heel, "toe": toe,
            "com": com, "foot_corners": foot_corners, "body_low": body_low}


def _link_local_boxes(robot: Robot, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Centres (in the link frame, world axes at zero rotation) and half sizes of link k's boxes."""
    link = robot.links[k]
    ref = (0.0, 0.0) if k == 0 else robot.joints[k - 1]
    centres = [(c[0] - ref[0], 0.0, c[1] - ref[1]) for c, _, _ in link.boxes]
    half = [(sx / 2, link.depth / 2, sy / 2) for _, sx, sy in link.boxes]
    return np.asarray(centres), np.asarray(half)


def _series(rec: rr.RecordingStream, entity: str, times: np.ndarray, values: np.ndarray, name: str,
            color: tuple[int, int, int], width: float = 1.5) -> None:
    rec.log(entity, rr.SeriesLines(colors=[color], names=[name], widths=[width]), static=True)
    rec.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=times)],
                     columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))


def _design_markdown(design: DesignConfig, settings: str, outcome: Outcome, threshold_mm: float) -> str:
    d = design
    return "\n".join([
        f"# Jump: {outcome.category}",
        "",
        "| pulley coordinate (Sigma0, theta = 0) | mm |",
        "|---|---|",
        f"| x_h (thigh pulley P1a, x) | {d.x_h:g} |",
        f"| y_h (thigh pulley P1a, y) | {d.y_h:g} |",
        f"| x_k (shank pulley P2a, x) | {d.x_k:g} |",
        f"| y_k (shank pulley P2a, y) | {d.y_k:g} |",
        "",
        "## Settings",
        "",
        settings,
        "",
        "## Outcome",
        "",
        "```",
        describe(outcome, threshold_mm),
        "```",
    ])


# ----- one jump -----------------------------------------------------------------------------------
def jump_blueprint() -> rrb.Blueprint:
    eye = rrb.EyeControls3D(position=(0.15, -1.3, 0.3), look_target=(0.15, 0.0, 0.2), eye_up=(0.0, 0.0, 1.0))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="robot (m; x forward, z up)", eye_controls=eye),
                rrb.TextDocumentView(origin="info", name="design and outcome"),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="plots/height", name="heel, toe, CoM height [mm]"),
                rrb.TimeSeriesView(origin="plots/joint_angles", name="joint angles [deg]"),
                rrb.TimeSeriesView(origin="plots/wire/tension", name="wire tension [N]"),
                rrb.TimeSeriesView(origin="plots/wire/travel", name="wire travel [mm]"),
                rrb.TimeSeriesView(origin="plots/contact", name="contact (0/1)"),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="sim_time"),
        collapse_panels=True,
    )


def recording_id(design: DesignConfig) -> str:
    return f"jump_x_h={design.x_h:g}_y_h={design.y_h:g}_x_k={design.x_k:g}_y_k={design.y_k:g}"


def write_jump_recording(path: Path, jumper_robot: Robot, wire: Wire, traj: Trajectory, outcome: Outcome,
                         design: DesignConfig, settings: str, threshold_mm: float,
                         geometry_period: float = GEOMETRY_PERIOD) -> Path:
    """Write one jump's replay to `path` (atomically) and return `path`. See the module docstring
    for the entities. `traj` must come from `simulate(..., record=True)` of this robot and wire."""
    robot = jumper_robot
    tmp, path = _atomic_save(path, None)
    t = np.asarray(traj.t, dtype=float)
    n = len(t)
    if n == 0:
        raise ValueError("empty trajectory: nothing to replay")
    qs = np.asarray(traj.q, dtype=float)
    dt = t[1] - t[0] if n > 1 else (outcome.t_end / max(outcome.steps, 1) or 1e-3)
    geo = kinematics(robot, wire, qs)
    # Contact flags describe the state after step k (time t[k] + dt), i.e. qs[k + 1]; the very last
    # post-step state is not stored, so its markers use the last stored pose (one step earlier).
    after = np.minimum(np.arange(n) + 1, n - 1)
    t_after = t + dt
    foot_contact = np.asarray(traj.foot_contact, dtype=bool)
    body_contact = np.asarray(traj.body_contact, dtype=bool)
    tension = np.asarray(traj.tension, dtype=float)
    length0 = wire.length(robot.crouch)
    travel = (length0 - np.asarray(traj.wire_length, dtype=float)) / MM

    stride = max(1, round(geometry_period / dt)) if dt > 0 else 1
    rows = np.arange(0, n, stride)
    if rows[-1] != n - 1:
        rows = np.append(rows, n - 1)
    t_geo = t[rows]

    rec = rr.RecordingStream(application_id=APP_ID, recording_id=recording_id(design))
    rec.save(tmp)
    rec.send_recording_name(f"jump {design.x_h:g}, {design.y_h:g}, {design.x_k:g}, {design.y_k:g} mm: "
                            f"{outcome.category}")
    rec.send_blueprint(jump_blueprint())

    # --- static scene ---
    xs = np.concatenate([geo["foot_corners"][..., 0].ravel(), geo["com"][:, 0]])
    x_lo, x_hi = float(xs.min()) - 0.3, float(xs.max()) + 0.3
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log("world/ground", rr.Boxes3D(centers=[((x_lo + x_hi) / 2, 0.0, -0.0025)],
                                       half_sizes=[((x_hi - x_lo) / 2, 0.1, 0.0025)],
                                       colors=[(120, 100, 80)], fill_mode="solid"), static=True)
    z_thr = threshold_mm * MM
    rec.log("world/threshold", rr.LineStrips3D([[(x_lo, 0.0, z_thr), (x_hi, 0.0, z_thr)]], colors=[(200, 60, 60)],
                                               radii=[0.0008], labels=[f"{threshold_mm:g} mm"]), static=True)
    rec.log("info/jump", rr.TextDocument(_design_markdown(design, settings, outcome, threshold_mm),
                                         media_type=rr.MediaType.MARKDOWN), static=True)

    # --- links: static boxes in the link frame, a transform per logged frame ---
    time_geo = [rr.TimeColumn("sim_time", duration=t_geo)]
    for k, name in enumerate(LINKS):
        centres, half = _link_local_boxes(robot, k)
        rec.log(f"world/robot/{name}", rr.Boxes3D(centers=centres, half_sizes=half, colors=[LINK_COLORS[name]],
                                                  fill_mode="solid", labels=None), static=True)
        rec.send_columns(f"world/robot/{name}", indexes=time_geo, columns=rr.Transform3D.columns(
            translation=_xz(geo["link_origin"][rows, k]), quaternion=_quat_xz(geo["link_angle"][rows, k])))

    # --- wire, pulleys, CoM ---
    rec.send_columns("world/wire", indexes=time_geo, columns=rr.LineStrips3D.columns(
        strips=_xz(geo["wire"][rows]),
        colors=np.asarray([TAUT if tension[r] > 0 else SLACK for r in rows], dtype=np.uint8)))
    rec.log("world/wire", rr.LineStrips3D.from_fields(radii=[0.0012]), static=True)
    rec.log("world/pulleys", rr.Points3D.from_fields(labels=["P0a", "P1a", "P2a", "P3a"], radii=[0.004],
                                                      colors=[(30, 30, 30)]), static=True)
    rec.send_columns("world/pulleys", indexes=time_geo,
                     columns=rr.Points3D.columns(positions=_xz(geo["wire"][rows]).reshape(-1, 3)).partition(
                         np.full(len(rows), 4)))
    rec.log("world/com", rr.Points3D.from_fields(labels=["CoM"], radii=[0.006], colors=[(0, 0, 0)]), static=True)
    rec.send_columns("world/com", indexes=time_geo, columns=rr.Points3D.columns(positions=_xz(geo["com"][rows])))

    # --- contact markers at t + dt (every step, so that no touch-down or fall is missed) ---
    foot_pts, foot_len, body_pts, body_len = [], [], [], []
    for k in range(n):
        corners = geo["foot_corners"][after[k]]
        if foot_contact[k]:
            low = corners[corners[:, 1] <= max(CONTACT_MARK, corners[:, 1].min())]
            foot_pts.extend(low)
            foot_len.append(len(low))
        else:
            foot_len.append(0)
        if body_contact[k]:
            body_pts.append(geo["body_low"][after[k]])
            body_len.append(1)
        else:
            body_len.append(0)
    time_after = [rr.TimeColumn("sim_time", duration=t_after)]
    rec.log("world/contact/foot", rr.Points3D.from_fields(radii=[0.005], colors=[(40, 200, 60)]), static=True)
    rec.send_columns("world/contact/foot", indexes=time_after, columns=rr.Points3D.columns(
        positions=_xz(np.asarray(foot_pts).reshape(-1, 2))).partition(foot_len))
    rec.log("world/contact/body", rr.Points3D.from_fields(radii=[0.012], colors=[(230, 20, 20)],
                                                          labels=["body contact"]), static=True)
    rec.send_columns("world/contact/body", indexes=time_after, columns=rr.Points3D.columns(
        positions=_xz(np.asarray(body_pts).reshape(-1, 2))).partition(body_len))

    # --- time series, every step ---
    _series(rec, "plots/height/heel", t, geo["heel"][:, 1] / MM, "heel", (200, 120, 30))
    _series(rec, "plots/height/toe", t, geo["toe"][:, 1] / MM, "toe", (40, 120, 200))
    _series(rec, "plots/height/com", t, geo["com"][:, 1] / MM, "CoM", (60, 60, 60))
    _series(rec, "plots/height/threshold", t, np.full(n, float(threshold_mm)), f"threshold {threshold_mm:g} mm",
            (200, 60, 60), 1.0)
    for i, (name, color) in enumerate((("hip", (230, 25, 75)), ("knee", (60, 180, 75)), ("ankle", (0, 130, 200)))):
        _series(rec, f"plots/joint_angles/{name}", t, np.degrees(qs[:, 3 + i]), f"{name} theta{i + 1}", color)
    _series(rec, "plots/joint_angles/trunk", t, np.degrees(qs[:, 2]), "trunk psi", (120, 120, 120))
    _series(rec, "plots/wire/tension", t, tension, "tension", TAUT[:3])
    _series(rec, "plots/wire/travel", t, travel, "travel (L0 - L)", (120, 60, 160))
    _series(rec, "plots/contact/foot", t_after, foot_contact.astype(float), "foot", (40, 200, 60))
    _series(rec, "plots/contact/body", t_after, body_contact.astype(float), "body", (230, 20, 20))
    return _finish(rec, tmp, path)


# ----- a whole sweep ------------------------------------------------------------------------------
def overview_blueprint() -> rrb.Blueprint:
    everything = rrb.VisibleTimeRange("y_k_index", start=rrb.TimeRangeBoundary.infinite(),
                                      end=rrb.TimeRangeBoundary.infinite())
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/", contents=["designs/**", "clusters/**", "paper/**", "axes/**"],
                              name="designs at the selected y_k (x_h, y_h, x_k in mm)"),
            rrb.Vertical(
                rrb.Spatial3DView(origin="/", contents=["designs/**", "clusters/**", "paper/**", "axes/**"],
                                  name="all y_k", time_ranges=[everything]),
                rrb.TextDocumentView(origin="info", name="y_k slice"),
                row_shares=[3, 1],
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline="y_k_index"),
        collapse_panels=True,
    )


def write_overview_recording(path: Path, outcomes: pd.DataFrame, paper_means: dict[int, tuple[float, float, float,
                             float]], labels: pd.Series | None) -> Path:
    """Write the sweep's design-space overview to `path` (atomically) and return `path`.

    `outcomes`: one row per design with x_h, y_h, x_k, y_k [mm] and category, optionally `cluster`
    (int, -1 for non-successes). `labels`, if given, are cluster labels aligned with `outcomes`' index
    and take the place of its `cluster` column (-1 or NaN: no cluster). `paper_means`: cluster number ->
    (x_h, y_h, x_k, y_k) [mm] of Table 2."""
    tmp, path = _atomic_save(path, None)
    df = outcomes.reset_index(drop=True)
    cluster = None
    if labels is not None:
        cluster = pd.Series(labels).reindex(outcomes.index).to_numpy()
    elif "cluster" in df.columns:
        cluster = df["cluster"].to_numpy()
    if cluster is not None:
        cluster = np.where(pd.isna(cluster), -1, cluster).astype(int)
    y_values = np.sort(df["y_k"].unique()) if len(df) else np.zeros(0)
    slice_of = {v: i for i, v in enumerate(y_values)}
    index = df["y_k"].map(slice_of).to_numpy(dtype=int) if len(df) else np.zeros(0, dtype=int)
    pos = df[["x_h", "y_h", "x_k"]].to_numpy(dtype=float)
    category = df["category"].astype(str).to_numpy()
    m = len(y_values)

    rec = rr.RecordingStream(application_id=APP_ID, recording_id=f"overview_{len(df)}_designs")
    rec.save(tmp)
    rec.send_recording_name(f"jumpwire overview: {len(df)} designs")
    rec.send_blueprint(overview_blueprint())
    seq = [rr.TimeColumn("y_k_index", sequence=np.arange(m))]

    def points(entity: str, mask: np.ndarray, color: tuple[int, int, int], radius: float) -> None:
        rec.log(entity, rr.Points3D.from_fields(colors=[color], radii=[radius]), static=True)
        order = np.argsort(index[mask], kind="stable")
        counts = np.bincount(index[mask], minlength=m)
        rec.send_columns(entity, indexes=seq,
                         columns=rr.Points3D.columns(positions=pos[mask][order].reshape(-1, 3)).partition(counts))

    extra = [c for c in dict.fromkeys(category) if c not in CATEGORIES]
    for cat in [*CATEGORIES, *extra]:
        mask = category == cat
        if mask.any():
            points(f"designs/{cat}", mask, CATEGORY_COLORS.get(cat, (0, 0, 0)), 0.6)
    if cluster is not None:
        for c in sorted(set(cluster[(cluster >= 0) & (category == "success")].tolist())):
            points(f"clusters/cluster_{c}", (cluster == c) & (category == "success"),
                   CLUSTER_COLORS[c % len(CLUSTER_COLORS)], 0.8)
    for i, mean in sorted(paper_means.items()):
        x_h, y_h, x_k, y_k = (float(v) for v in mean)
        rec.log(f"paper/cluster_{i}", rr.Points3D([(x_h, y_h, x_k)], radii=[1.5], colors=[(0, 0, 0)],
                                                  labels=[f"paper cluster {i} (y_k {y_k:g})"], show_labels=True),
                static=True)
    if len(df):
        lo, hi = pos.min(axis=0), pos.max(axis=0)
        span = np.maximum(hi - lo, 1.0)
        rec.log("axes", rr.Arrows3D(origins=[lo, lo, lo], vectors=np.diag(span), colors=[(200, 0, 0), (0, 160, 0),
                                                                                       (0, 0, 200)],
                                    labels=["x_h [mm]", "y_h [mm]", "x_k [mm]"], show_labels=True), static=True)
        texts = []
        for i, v in enumerate(y_values):
            here = category[index == i]
            counts = ", ".join(f"{cat} {int((here == cat).sum())}" for cat in dict.fromkeys(here))
            texts.append(f"**y_k = {v:g} mm** (slice {i + 1} of {m}): {len(here)} designs; {counts}")
        rec.send_columns("info/y_k", indexes=seq, columns=rr.TextDocument.columns(
            text=texts, media_type=[rr.MediaType.MARKDOWN] * m))
    return _finish(rec, tmp, path)


__all__ = ["kinematics", "write_jump_recording", "write_overview_recording", "jump_blueprint", "overview_blueprint",
           "recording_id", "math"]
