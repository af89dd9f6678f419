"""Rerun recordings (.rrd): one per replayed jump, and one overview of a whole sweep.

Open either with `rerun file.rrd` (`python -m pipeline.view` opens the newest overview). Each file is
written to `<name>.rrd.tmp` and renamed into place, so a reader never sees half a recording. Whole
trajectories go out column-wise (`send_columns` with a `TimeColumn`), one chunk per entity.

Jump recording (`write_jump_recording`), timeline `sim_time` (simulated seconds). A run of n steps
has n + 1 states (`trajectory_states`): the Trajectory's rows, row k the state *before* step k at
t = k dt (the crouch first), and the state after the last step (`q_end` at `t_end`). State k + 1 is
the state after step k, the one the outcome rules (maxima, contacts) look at. The 3D world is in
metres: x forward, z up, y the out-of-plane depth (the robot moves in the x-z plane; y = 0 is its
mid-plane). The blueprint opens the 3D view as a side view along +y, framed on everything the run draws
(`jump_frame`, `side_eye`); the 3D view draws no text labels (they would cover the links): hovering names
a mark, and `info/key` says what each mark is.

- `world/ground`              static slab whose top face is z = 0, spanning the framed x range
- `world/threshold`           static line at the jump-height threshold (200 mm), for reference
- (the wire, the wire points, the CoM, the contact markers and the threshold line lie in the plane
  y = -(depth/2 + 3 mm), just in front of the links as the side-view camera sees them, so that the solid
  boxes do not hide them)
- `world/robot/{trunk,thigh,shank,foot}`
                              the link's Table 1 box(es), `link.depth` deep (the trunk's entity also
                              holds the actuator box), placed by a Transform3D (translation and
                              rotation, both re-logged in every row) of the link frame: origin at Sigma0's
                              origin for the trunk and at the proximal joint otherwise, rotated by
                              psi + theta1 + ... + thetak about -y
- `world/robot/trunk/P0a`, `.../thigh/P1a`, `.../shank/P2a`, `.../foot/P3a`
                              the wire's four points (actuator exit, thigh pulley, shank pulley, wire end)
                              as labelled points fixed in their link's frame
- `world/robot/foot/contact`  green points at the foot-box corners within 1 mm of the ground while the
                              engine reports foot contact; empty in flight (logged when the set changes)
- `world/wire`                line strip P0a-P1a-P2a-P3a; orange while the wire pulls (tension > 0), grey
                              once it is slack (after lift-off)
- `world/com`                 the whole robot's centre of mass
- `world/contact/body`        red "body contact" marker at the lowest corner of trunk, actuator, thigh and
                              shank when one of them touches the ground (a fall ends the run)
- `plots/height`              [mm] heel, toe and CoM height and the threshold, one row per state (n + 1):
                              its maxima over the run are the outcome's max_heel, max_toe, max_com
- `plots/joint_angles`        [deg] hip, knee, ankle (theta1..3) and the trunk's lean psi, one row per state
- `plots/wire/tension`        [N] the tension applied during each step, one row per step (at its start)
- `plots/wire/travel`         [mm] wire shortening from the crouch, (L0 - L) * 1000, one row per state
- `plots/contact`             0/1 foot and body contact as reported by step k, i.e. of state k + 1 at
                              t + dt (rows where a flag changes, plus the first and the last; drawn as steps)
- `info/jump`                 markdown: the design, the settings and `pipeline.sim.outcome.describe(...)`
- `info/key`                  markdown: what each mark of the 3D view is

3D geometry is logged every `geometry_period` of simulated time (2 ms by default: every second state
at dt = 1 ms), at the final state, and at every state where a contact marker appears, moves or goes
(so a marker is always drawn on the pose it was found at); the plots hold every state. The wire is
orange in a state from which a step pulls; the final state counts as pulling if the last step pulled
and left the foot on the ground. A run that ends in a blow-up (non-finite final state) is drawn up to
its last finite state, the Trajectory's last row. Size: ~170 KB fixed (blueprint, per-entity headers)
plus ~150 bytes per step, i.e. ~250 KB for a 400-step jump and ~470 KB for 2000 steps (2 s at
dt = 1 ms, the longest run at the default `sim.max_time`); ~640 KB for 4000 steps at dt = 0.5 ms.

Overview recording (`write_overview_recording`), timeline `y_k_index` (sequence). Every design is a
point at (x_h, y_h, x_k) in millimetres; y_k, the fourth coordinate, is the timeline: index i holds
the designs with the i-th smallest y_k (scrub it; `info/y_k` names the value and counts the
categories). Every entity has a row at every index (empty where it has no design), so the latest-at
view never shows a stale slice. A second 3D view (infinite visible time range) shows all y_k at once.

- `designs/<category>`        one entity per outcome category present (`pipeline.sim.outcome.CATEGORIES`),
                              colour = category, so that categories can be toggled
- `clusters/cluster_<c>`      the successes again, coloured by cluster label (when labels are given)
- `paper/cluster_<i>`         static labelled markers at the paper's Table 2 cluster means (their y_k is
                              in the label)
- `axes`                      static arrows along x_h, y_h, x_k from the grid's lowest corner
- `info/y_k`                  markdown per index: the y_k value and the designs per category
- `info/legend`               static markdown: colour -> category, cluster and paper marker, with counts
"""

from __future__ import annotations

import hashlib
import os
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

from pipeline.config import DesignConfig
from pipeline.model.robot import LINKS, MM, Point, Robot, box_corners
from pipeline.model.tendon import DegenerateGeometry, Wire
from pipeline.sim.jumper import Trajectory
from pipeline.sim.outcome import CATEGORIES, SUCCESS, Outcome, describe

APP_ID = "jumpwire"
GEOMETRY_PERIOD = 2e-3  # [s] simulated time between logged 3D frames (OUR CHOICE: display only)
CONTACT_MARK = 1e-3  # [m] foot corners this close to the ground are drawn as contact points (display only)
OVERLAY_GAP = 3e-3  # [m] wire, pulleys, CoM and contacts are drawn this far in front of the links' front face
HEIGHT_SERIES = ("heel", "toe", "CoM", "threshold")
ANGLE_SERIES = ("hip theta1", "knee theta2", "ankle theta3", "trunk psi")
CONTACT_SERIES = ("foot", "body")

LINK_COLORS = {"trunk": (90, 110, 160), "thigh": (70, 150, 200), "shank": (70, 180, 160), "foot": (200, 170, 60)}
TAUT, SLACK = (255, 120, 20), (150, 150, 150)
CATEGORY_COLORS = {
    "degenerate_geometry": (60, 60, 60),
    "unstable": (220, 30, 30),
    "no_liftoff": (160, 160, 160),
    "too_low": (60, 110, 220),
    "fell": (240, 140, 30),
    "unfinished": (160, 80, 200),
    "success": (40, 180, 70),
}
CATEGORY_COLOR_NAMES = {"degenerate_geometry": "dark grey", "unstable": "red", "no_liftoff": "light grey",
                        "too_low": "blue", "fell": "orange", "unfinished": "purple", "success": "green"}
CLUSTER_COLORS = ((230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180),
                  (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212), (0, 128, 128))
CLUSTER_COLOR_NAMES = ("crimson", "green", "blue", "orange", "purple", "cyan", "magenta", "lime", "pink", "teal")
VIEW_FOV_Y = np.radians(55.0)  # the Rerun viewer's default vertical field of view (its 3D eye)
VIEW_ASPECT = 1.5  # width / height of the jump layout's 3D view at a common window size (framing only)
FRAME_MARGIN = 0.04  # [m] free space around the robot's motion in the 3D view and beyond the ground's ends
GROUND_THICKNESS = 0.01  # [m] thick enough to read as ground in a side view


# ----- geometry -----------------------------------------------------------------------------------
def kinematics(robot: Robot, wire: Wire, qs: Sequence[Sequence[float]]) -> dict[str, np.ndarray]:
    """World (x, z) geometry [m] of the states `qs`: link frame origins and absolute angles, the wire
    points, heel, toe, CoM, the foot box's corners and the lowest corner of the other links."""
    q = np.asarray(qs, dtype=float).reshape(-1, 6)
    place = robot.place(q)
    corners, link_of = robot.corners(place)
    body = corners[:, link_of != 3]
    geometry = {
        "link_origin": place.shift, "wire": wire.world_points(place),
        "heel": robot.points(place, 3, robot.heel)[:, 0], "toe": robot.points(place, 3, robot.toe)[:, 0],
        "com": robot.coms(place), "foot_corners": robot.points(place, 3, box_corners(*robot.links[3].boxes[0])),
        "body_low": body[np.arange(len(q)), np.argmin(body.imag, axis=1)],
    }
    out = {name: np.stack([value.real, value.imag], axis=-1) for name, value in geometry.items()}
    out["link_angle"] = robot.link_angles(q)
    return out


def _xz(points: np.ndarray, y: float = 0.0) -> np.ndarray:
    """(..., 2) world (x, z) -> (..., 3) world (x, y, z)."""
    points = np.asarray(points, dtype=float)
    return np.stack([points[..., 0], np.full(points.shape[:-1], y), points[..., 1]], axis=-1)


def _quat_xz(angle: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of counter-clockwise rotations by `angle` in the x-z plane (x towards z),
    i.e. about -y."""
    half = 0.5 * np.asarray(angle, dtype=float)
    zero = np.zeros_like(half)
    return np.stack([zero, -np.sin(half), zero, np.cos(half)], axis=-1)


def _local(robot: Robot, k: int, p: Point, y: float = 0.0) -> tuple[float, float, float]:
    """Link k's body-fixed point p (Sigma0 at theta = 0) in that link's frame, as (x, y, z)."""
    ref = (0.0, 0.0) if k == 0 else robot.joints[k - 1]
    return (p[0] - ref[0], y, p[1] - ref[1])


def _changes(values: np.ndarray) -> np.ndarray:
    """Row indices where `values` (n, ...) differs from the previous row, plus the first row."""
    flat = values.reshape(len(values), -1)
    return np.flatnonzero(np.r_[True, (flat[1:] != flat[:-1]).any(axis=1)])


# ----- writing ------------------------------------------------------------------------------------
def _write(path: Path, recording_id: str, name: str, blueprint: rrb.Blueprint,
           fill: Callable[[rr.RecordingStream], None]) -> Path:
    """A fresh stream saving to `<path>.rrd.tmp`, filled by `fill`, then renamed onto `path`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".rrd.tmp")
    rec = rr.RecordingStream(application_id=APP_ID, recording_id=recording_id)
    try:
        rec.save(tmp)
        rec.send_recording_name(name)
        rec.send_blueprint(blueprint)
        fill(rec)
        rec.flush()
    finally:
        rec.disconnect()
    os.replace(tmp, path)
    return path


def _series_style(rec: rr.RecordingStream, entity: str, names: Sequence[str], colors: Sequence[tuple[int, int, int]],
                  **kwargs: object) -> None:
    rec.log(entity, rr.SeriesLines(colors=list(colors), names=list(names), widths=[1.5] * len(names), **kwargs),
            static=True)


def _scalars(rec: rr.RecordingStream, entity: str, times: np.ndarray, values: np.ndarray) -> None:
    """One row per time; `values` (n,) or (n, m) for m series in one entity."""
    values = np.asarray(values, dtype=float)
    columns = rr.Scalars.columns(scalars=values.reshape(-1))
    if values.ndim == 2:
        columns = columns.partition(np.full(len(values), values.shape[1]))
    rec.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=times)], columns=columns)


def jump_markdown(design: DesignConfig, settings: str, outcome: Outcome, threshold_mm: float) -> str:
    d = design
    return "\n".join([
        f"# Jump: {outcome.category}",
        "",
        "| pulley (Sigma0, theta = 0) | mm |",
        "|---|---|",
        f"| x_h (thigh pulley P1a) | {d.x_h:g} |",
        f"| y_h (thigh pulley P1a) | {d.y_h:g} |",
        f"| x_k (shank pulley P2a) | {d.x_k:g} |",
        f"| y_k (shank pulley P2a) | {d.y_k:g} |",
        "",
        f"**Settings:** {settings}",
        "",
        "```",
        describe(outcome, threshold_mm),
        "```",
    ])


def view_key(threshold_mm: float) -> str:
    """What each mark in the jump's 3D view is: the view carries no labels of its own, so none covers a link."""
    return "\n".join([
        "# 3D view key",
        "",
        "Side view along the depth axis (drag to orbit, double-click to reset; hover a mark for its name).",
        "",
        "- **boxes**: trunk with actuator (dark blue), thigh (blue), shank (teal), foot (yellow)",
        "- **small dark dots**: the wire's points P0a (actuator exit), P1a (thigh pulley), P2a (shank pulley), "
        "P3a (wire end on the foot)",
        "- **line through them**: the wire, orange while it pulls, grey once slack",
        "- **black dot**: the robot's centre of mass",
        "- **green dots**: foot corners on the ground",
        "- **red dot**: trunk, actuator, thigh or shank on the ground (a fall)",
        f"- **red line**: the {threshold_mm:g} mm jump-height threshold",
        "- **brown slab**: the ground, top face at z = 0",
    ])


def jump_frame(geo: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) world (x, z) corners [m] of everything the 3D view draws over the whole run, with a margin."""
    points = np.concatenate([geo[k].reshape(-1, 2) for k in ("link_origin", "wire", "foot_corners", "com")])
    lo = np.minimum(points.min(axis=0), (np.inf, 0.0)) - FRAME_MARGIN
    hi = points.max(axis=0) + FRAME_MARGIN
    return lo, hi


def side_eye(lo: np.ndarray, hi: np.ndarray) -> rrb.EyeControls3D:
    """A camera on the -y side (the links' front) looking along +y at the middle of the box (lo, hi) in the
    x-z plane, far enough back that the whole box fits the view: a side view of the jump at the robot's scale."""
    centre, size = (lo + hi) / 2, hi - lo
    half = np.tan(VIEW_FOV_Y / 2)
    distance = max(size[1] / (2 * half), size[0] / (2 * half * VIEW_ASPECT))
    return rrb.EyeControls3D(position=(centre[0], -distance, centre[1]), look_target=(centre[0], 0.0, centre[1]),
                             eye_up=(0.0, 0.0, 1.0))


def jump_blueprint(eye: rrb.EyeControls3D) -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="robot, side view [m]: x forward, z up", eye_controls=eye),
                rrb.Horizontal(
                    rrb.TextDocumentView(origin="info/jump", name="design and outcome"),
                    rrb.TextDocumentView(origin="info/key", name="3D view key"),
                    column_shares=[1, 1],
                ),
                row_shares=[3, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="plots/height", name="height [mm]"),
                rrb.TimeSeriesView(origin="plots/joint_angles", name="joint angles [deg]"),
                rrb.TimeSeriesView(origin="plots/wire/tension", name="wire tension [N]"),
                rrb.TimeSeriesView(origin="plots/wire/travel", name="wire travel [mm]"),
                rrb.TimeSeriesView(origin="plots/contact", name="contact (0/1)"),
            ),
            column_shares=[3, 2],
        ),
    )


def jump_recording_id(design: DesignConfig, settings: str) -> str:
    """Deterministic, and distinct per design and settings: the viewer merges files that share an id."""
    d = design
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/jump/{d.x_h!r}/{d.y_h!r}/{d.x_k!r}/{d.y_k!r}/{settings}"))


def trajectory_states(traj: Trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times (m,) [s], q (m, 6), taut (m,)) of every state of a recorded run: the n rows of `traj` (state k,
    before step k) followed by the state after the last step (`q_end` at `t_end`), m = n + 1; m = n when
    the final state is missing or not finite (a blow-up). `taut`: a step pulls from this state (tension > 0);
    for the final state, whether the last step pulled and left the foot on the ground."""
    t = np.asarray(traj.t, dtype=float)
    q = np.asarray(traj.q, dtype=float).reshape(len(t), -1)
    taut = np.asarray(traj.tension, dtype=float) > 0
    end = np.asarray(traj.q_end, dtype=float)
    if len(t) and end.shape == (q.shape[1],) and np.isfinite(end).all():
        last = bool(taut[-1] and traj.foot_contact[-1]) if len(traj.foot_contact) == len(t) else False
        return np.r_[t, float(traj.t_end)], np.vstack([q, end]), np.r_[taut, last]
    return t, q, taut


@dataclass(frozen=True)
class JumpScene:
    """What the 3D view of one recorded jump draws, computed once from its trajectory: the single-jump
    recording and the side-by-side ensemble recording (`pipeline.study.ensemble_replay`) share it."""

    robot: Robot
    wire: Wire
    t: np.ndarray  # [s] the m state times (`trajectory_states`)
    qs: np.ndarray  # (m, 6) the states
    taut: np.ndarray  # (m,) a step pulls from this state
    geo: dict[str, np.ndarray]  # `kinematics` of the states
    n: int  # steps
    rows: np.ndarray  # the states whose 3D frame is logged
    after: np.ndarray  # (n,) the state each step's contact flags describe
    t_after: np.ndarray  # (n,) [s] its time
    on: np.ndarray  # (n, 4) foot-box corners drawn as contact points
    body_contact: np.ndarray  # (n,)
    lo: np.ndarray  # world (x, z) corners [m] of everything drawn (`jump_frame`)
    hi: np.ndarray
    depth: float  # [m] the deepest link
    front: float  # [m] the y of the overlay plane, the viewer's side of the links


def jump_scene(robot: Robot, wire: Wire, traj: Trajectory, geometry_period: float = GEOMETRY_PERIOD) -> JumpScene:
    """The `JumpScene` of a recorded run (`simulate(..., record=True)` with this robot and wire)."""
    n = len(traj.t)
    if n == 0:
        raise ValueError("empty trajectory: nothing to replay")
    t, qs, taut = trajectory_states(traj)  # m = n + 1 states (n after a blow-up)
    m = len(t)
    geo = kinematics(robot, wire, qs)
    foot_contact = np.asarray(traj.foot_contact, dtype=bool)
    body_contact = np.asarray(traj.body_contact, dtype=bool)
    after = np.minimum(np.arange(n) + 1, m - 1)  # the state each step's contact flags describe
    t_after = t[1:] if m > n else t + traj.dt  # [s] the time of the state each step's flags describe
    # contact markers: foot-box corners on the ground while the foot touches, the body's lowest corner
    heights = geo["foot_corners"][after, :, 1]
    on = foot_contact[:, None] & (heights <= np.maximum(CONTACT_MARK, heights.min(axis=1, keepdims=True)))
    stride = max(1, round(geometry_period / traj.dt))
    rows = np.unique(np.r_[np.arange(0, m, stride), m - 1, after[_changes(on)], after[_changes(body_contact)]])
    depth = max(link.depth for link in robot.links)
    lo, hi = jump_frame(geo)
    return JumpScene(robot=robot, wire=wire, t=t, qs=qs, taut=taut, geo=geo, n=n, rows=rows, after=after,
                     t_after=t_after, on=on, body_contact=body_contact, lo=lo, hi=hi, depth=depth,
                     front=-depth / 2 - OVERLAY_GAP)


def log_scene(rec: rr.RecordingStream, root: str, s: JumpScene, threshold_mm: float,
              link_colors: dict[str, tuple[int, int, int]] | None = None, link_label: str | None = None) -> None:
    """The jump's 3D entities under `root` (ground, threshold, links, wire points, wire, CoM, contact
    markers; module docstring). `link_colors` overrides LINK_COLORS; `link_label` is shown on hovering a link."""
    robot, wire, geo, t, rows = s.robot, s.wire, s.geo, s.t, s.rows
    depth, front = s.depth, s.front
    colors = LINK_COLORS if link_colors is None else link_colors
    at_rows = [rr.TimeColumn("sim_time", duration=t[rows])]
    x_lo, x_hi = float(s.lo[0]), float(s.hi[0])
    rec.log(f"{root}/ground", rr.Boxes3D(centers=[((x_lo + x_hi) / 2, 0.0, -GROUND_THICKNESS / 2)],
                                         half_sizes=[((x_hi - x_lo) / 2, depth / 2 + OVERLAY_GAP,
                                                      GROUND_THICKNESS / 2)],
                                         colors=[(120, 100, 80)], fill_mode="solid"), static=True)
    z = threshold_mm * MM
    rec.log(f"{root}/threshold", rr.LineStrips3D([[(x_lo, front, z), (x_hi, front, z)]], colors=[(200, 60, 60)],
                                                 radii=[0.0008], labels=[f"threshold {threshold_mm:g} mm"],
                                                 show_labels=False), static=True)
    wire_ends = (robot.p0a, wire.p1a, wire.p2a, robot.p3a)
    for k, name in enumerate(LINKS):
        link = robot.links[k]
        entity = f"{root}/robot/{name}"
        label = {} if link_label is None else {"labels": [link_label] * len(link.boxes), "show_labels": False}
        rec.log(entity, rr.Boxes3D(centers=[_local(robot, k, c) for c, _, _ in link.boxes],
                                   half_sizes=[(sx / 2, link.depth / 2, sy / 2) for _, sx, sy in link.boxes],
                                   colors=[colors[name]], fill_mode="solid", **label), static=True)
        rec.send_columns(entity, indexes=at_rows, columns=rr.Transform3D.columns(
            translation=_xz(geo["link_origin"][rows, k]), quaternion=_quat_xz(geo["link_angle"][rows, k])))
        rec.log(f"{entity}/P{k}a", rr.Points3D([_local(robot, k, wire_ends[k], front)], radii=[0.004],
                                               colors=[(30, 30, 30)], labels=[f"P{k}a"],
                                               show_labels=False), static=True)

    rec.send_columns(f"{root}/wire", indexes=at_rows,
                     columns=rr.LineStrips3D.columns(strips=_xz(geo["wire"][rows], front)))
    change = _changes(s.taut[rows])
    rec.send_columns(f"{root}/wire", indexes=[rr.TimeColumn("sim_time", duration=t[rows][change])],
                     columns=rr.LineStrips3D.columns(colors=[TAUT if v else SLACK for v in s.taut[rows][change]],
                                                     radii=np.full(len(change), 0.0012)))
    rec.log(f"{root}/com", rr.Points3D.from_fields(radii=[0.006], colors=[(0, 0, 0)], labels=["CoM"],
                                                   show_labels=False), static=True)
    rec.send_columns(f"{root}/com", indexes=at_rows,
                     columns=rr.Points3D.columns(positions=_xz(geo["com"][rows], front)))

    # contact markers, logged at the state they describe (t + dt) whenever they change
    on, after, body_contact = s.on, s.after, s.body_contact
    foot_change, body_change = _changes(on), _changes(body_contact)
    foot_local = np.asarray([_local(robot, 3, c, front) for c in box_corners(*robot.links[3].boxes[0])])
    rec.log(f"{root}/robot/foot/contact", rr.Points3D.from_fields(radii=[0.005], colors=[(40, 200, 60)]),
            static=True)
    rec.send_columns(f"{root}/robot/foot/contact",
                     indexes=[rr.TimeColumn("sim_time", duration=s.t_after[foot_change])],
                     columns=rr.Points3D.columns(positions=np.concatenate(
                         [foot_local[on[k]] for k in foot_change]).reshape(-1, 3))
                     .partition(on[foot_change].sum(axis=1)))
    rec.log(f"{root}/contact/body", rr.Points3D.from_fields(radii=[0.012], colors=[(230, 20, 20)],
                                                            labels=["body contact"], show_labels=False), static=True)
    rec.send_columns(f"{root}/contact/body", indexes=[rr.TimeColumn("sim_time", duration=s.t_after[body_change])],
                     columns=rr.Points3D.columns(positions=_xz(np.asarray(
                         [geo["body_low"][after[k]] for k in body_change if body_contact[k]]).reshape(-1, 2),
                         front)).partition(body_contact[body_change].astype(int)))


def write_jump_recording(path: Path, jumper_robot: Robot, wire: Wire, traj: Trajectory, outcome: Outcome,
                         design: DesignConfig, settings: str, threshold_mm: float,
                         geometry_period: float = GEOMETRY_PERIOD) -> Path:
    """Write one jump's replay (entities: module docstring) atomically to `path`; returns `path`.

    `traj` comes from `simulate(cfg, design, record=True)` with this robot and wire; `settings` is
    `pipeline.sim.jumper.settings_line(spec)`; `threshold_mm` is `cfg.outcome.height_threshold`."""
    robot = jumper_robot
    scene = jump_scene(robot, wire, traj, geometry_period)
    t, qs, geo, n = scene.t, scene.qs, scene.geo, scene.n
    m = len(t)
    tension = np.asarray(traj.tension, dtype=float)
    foot_contact = np.asarray(traj.foot_contact, dtype=bool)
    body_contact = scene.body_contact
    length = np.asarray(traj.wire_length, dtype=float)
    if m > n:
        try:
            final = wire.length((qs[-1, 3], qs[-1, 4], qs[-1, 5]))
        except DegenerateGeometry:
            final = np.nan
        length = np.r_[length, final]
    travel = (wire.length(robot.crouch) - length) / MM

    def fill(rec: rr.RecordingStream) -> None:
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        log_scene(rec, "world", scene, threshold_mm)
        rec.log("info/jump", rr.TextDocument(jump_markdown(design, settings, outcome, threshold_mm),
                                             media_type=rr.MediaType.MARKDOWN), static=True)
        rec.log("info/key", rr.TextDocument(view_key(threshold_mm), media_type=rr.MediaType.MARKDOWN), static=True)

        # plots
        _series_style(rec, "plots/height", HEIGHT_SERIES, [(200, 120, 30), (40, 120, 200), (60, 60, 60), (200, 60, 60)])
        _scalars(rec, "plots/height", t, np.column_stack(
            [geo["heel"][:, 1] / MM, geo["toe"][:, 1] / MM, geo["com"][:, 1] / MM, np.full(m, float(threshold_mm))]))
        _series_style(rec, "plots/joint_angles", ANGLE_SERIES,
                      [(230, 25, 75), (60, 180, 75), (0, 130, 200), (120, 120, 120)])
        _scalars(rec, "plots/joint_angles", t, np.degrees(qs[:, [3, 4, 5, 2]]))
        _series_style(rec, "plots/wire/tension", ["tension"], [TAUT])
        _scalars(rec, "plots/wire/tension", t[:n], tension)
        _series_style(rec, "plots/wire/travel", ["travel L0 - L"], [(120, 60, 160)])
        _scalars(rec, "plots/wire/travel", t, travel)
        flags = np.column_stack([foot_contact, body_contact]).astype(float)
        change = np.unique(np.r_[_changes(flags), n - 1])
        _series_style(rec, "plots/contact", CONTACT_SERIES, [(40, 200, 60), (230, 20, 20)],
                      interpolation_mode="stepafter")
        _scalars(rec, "plots/contact", scene.t_after[change], flags[change])

    name = f"jump ({design.x_h:g}, {design.y_h:g}, {design.x_k:g}, {design.y_k:g}) mm: {outcome.category}"
    return _write(path, jump_recording_id(design, settings), name, jump_blueprint(side_eye(scene.lo, scene.hi)), fill)


# ----- a whole sweep ------------------------------------------------------------------------------
def overview_blueprint() -> rrb.Blueprint:
    contents = ["designs/**", "clusters/**", "paper/**", "axes/**"]
    everything = rrb.VisibleTimeRange("y_k_index", start=rrb.TimeRangeBoundary.infinite(),
                                      end=rrb.TimeRangeBoundary.infinite())
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/", contents=contents, name="designs at the selected y_k: x_h, y_h, x_k [mm]"),
            rrb.Vertical(
                rrb.Spatial3DView(origin="/", contents=contents, name="all y_k", time_ranges=[everything]),
                rrb.TextDocumentView(origin="info/y_k", name="y_k slice"),
                rrb.TextDocumentView(origin="info/legend", name="colours"),
                row_shares=[3, 1, 5],
            ),
            column_shares=[3, 2],
        ),
    )


def _designs(n: int) -> str:
    return f"{n} design{'s' if n != 1 else ''}"


def overview_legend(counts: dict[str, int], clusters: dict[int, int], paper_means: Sequence[int]) -> str:
    """Colour -> meaning for the overview's points (the viewer draws no legend for a 3D view)."""
    lines = ["# Colours", "", "Outcome categories (entity `designs/<category>`):", ""]
    for cat, n in counts.items():
        r, g, b = CATEGORY_COLORS.get(cat, (0, 0, 0))
        lines.append(f"- **{CATEGORY_COLOR_NAMES.get(cat, 'black')}** #{r:02x}{g:02x}{b:02x}: `{cat}`, {_designs(n)}")
    if clusters:
        lines += ["", "Our Ward clusters, larger dots (entity `clusters/cluster_<c>`):", ""]
    for c, n in clusters.items():
        r, g, b = CLUSTER_COLORS[c % len(CLUSTER_COLORS)]
        lines.append(f"- **{CLUSTER_COLOR_NAMES[c % len(CLUSTER_COLORS)]}** #{r:02x}{g:02x}{b:02x}: "
                     f"cluster {c}, {_designs(n)}")
    if paper_means:
        lines += ["", f"- **black, large, labelled**: the paper's Table 2 means ({len(paper_means)}, "
                      "entity `paper/cluster_<i>`)"]
    lines += ["", "Toggle an entity's visibility in the blueprint panel."]
    return "\n".join(lines)


def write_overview_recording(path: Path, outcomes: pd.DataFrame,
                             paper_means: dict[int, tuple[float, float, float, float]],
                             labels: pd.Series | None) -> Path:
    """Write the sweep's design-space overview (entities: module docstring) atomically to `path`.

    `outcomes`: one row per design with x_h, y_h, x_k, y_k [mm] and `category`, optionally `cluster`
    (int, -1 for non-successes). `labels`: cluster labels, used instead of the `cluster` column when given;
    matched on the `outcomes` column named like their index (e.g. `design_id`), else on `outcomes.index`;
    designs without a label (missing, -1 or NaN) belong to no cluster. `paper_means`: Table 2's cluster
    number -> (x_h, y_h, x_k, y_k) [mm]."""
    cluster = None
    if labels is not None:
        labels = pd.Series(labels)
        key = labels.index.name
        keys = outcomes[key] if key is not None and key in outcomes.columns else outcomes.index
        cluster = labels.reindex(keys).to_numpy(dtype=float)
    elif "cluster" in outcomes.columns:
        cluster = outcomes["cluster"].to_numpy(dtype=float)
    if cluster is not None:
        cluster = np.where(np.isnan(cluster), -1, cluster).astype(int)
    y_values = np.sort(outcomes["y_k"].unique())
    m = len(y_values)
    index = np.searchsorted(y_values, outcomes["y_k"].to_numpy())
    pos = outcomes[["x_h", "y_h", "x_k"]].to_numpy(dtype=float)
    category = outcomes["category"].astype(str).to_numpy()
    present = set(category)
    ordered = [c for c in CATEGORIES if c in present] + sorted(present - set(CATEGORIES))

    success = category == SUCCESS
    cluster_sizes = {} if cluster is None else {
        c: int((success & (cluster == c)).sum()) for c in sorted(set(cluster[success & (cluster >= 0)].tolist()))}

    def fill(rec: rr.RecordingStream) -> None:
        seq = [rr.TimeColumn("y_k_index", sequence=np.arange(m))]
        rec.log("info/legend", rr.TextDocument(overview_legend({c: int((category == c).sum()) for c in ordered},
                                                               cluster_sizes, sorted(paper_means)),
                                               media_type=rr.MediaType.MARKDOWN), static=True)

        def points(entity: str, mask: np.ndarray, color: tuple[int, int, int], ui_radius: float) -> None:
            rec.log(entity, rr.Points3D.from_fields(colors=[color], radii=rr.Radius.ui_points([ui_radius])),
                    static=True)
            order = np.argsort(index[mask], kind="stable")
            rec.send_columns(entity, indexes=seq, columns=rr.Points3D.columns(
                positions=pos[mask][order].reshape(-1, 3)).partition(np.bincount(index[mask], minlength=m)))

        for cat in ordered:
            points(f"designs/{cat}", category == cat, CATEGORY_COLORS.get(cat, (0, 0, 0)), 3.0)
        if cluster is not None:
            for c in cluster_sizes:
                points(f"clusters/cluster_{c}", success & (cluster == c), CLUSTER_COLORS[c % len(CLUSTER_COLORS)], 4.0)
        for i, mean in sorted(paper_means.items()):
            x_h, y_h, x_k, y_k = (float(v) for v in mean)
            marker = rr.Points3D([(x_h, y_h, x_k)], radii=rr.Radius.ui_points([8.0]), colors=[(0, 0, 0)],
                                 labels=[f"paper cluster {i} (y_k {y_k:g} mm)"], show_labels=True)
            rec.log(f"paper/cluster_{i}", marker, static=True)
        if m:
            lo = pos.min(axis=0)
            span = np.maximum(pos.max(axis=0) - lo, 1.0)
            rec.log("axes", rr.Arrows3D(origins=[lo] * 3, vectors=np.diag(span),
                                        colors=[(200, 0, 0), (0, 160, 0), (0, 0, 200)],
                                        labels=["x_h [mm]", "y_h [mm]", "x_k [mm]"], show_labels=True), static=True)
            texts = []
            for i, v in enumerate(y_values):
                here = category[index == i]
                counts = ", ".join(f"{c} {int((here == c).sum())}" for c in ordered if (here == c).any())
                texts.append(f"**y_k = {v:g} mm** (index {i} of {m - 1}): {len(here)} designs; {counts}")
            rec.send_columns("info/y_k", indexes=seq, columns=rr.TextDocument.columns(
                text=texts, media_type=[rr.MediaType.MARKDOWN] * m))

    digest = hashlib.sha256(pd.util.hash_pandas_object(outcomes[["x_h", "y_h", "x_k", "y_k", "category"]],
                                                       index=False).to_numpy().tobytes()).hexdigest()
    return _write(path, str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/overview/{digest}")),
                  f"jumpwire overview: {len(outcomes)} designs", overview_blueprint(), fill)
