"""One jump's Rerun recording: the robot in a side view, its wire, contacts and plots (docs/recordings.md
lists every entity). Timeline `sim_time` in simulated seconds; a run of n steps has n + 1 states, row k
the state before step k (the crouch first) and then the state after the last step. 3D frames are logged
every `geometry_period` and wherever a contact marker changes; the plots hold every state. The viewer
opens playing lift-off to apex in a slow loop; each plot names its curves' colours in its title instead
of a legend over them. The scene (`jump_scene`, `log_scene`) is shared with the ensemble recording."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline.config import DesignConfig, TendonModel
from pipeline.model.robot import LINKS, MM, Point, Robot, box_corners
from pipeline.model.tendon import DegenerateGeometry, Wire
from pipeline.outputs.events import APEX, CROUCH, LIFTOFF, jump_events
from pipeline.outputs.palette import LINK_COLORS, SLACK, TAUT
from pipeline.outputs.recordings.stream import scalars, series_style, write_recording
from pipeline.sim.describe import describe
from pipeline.sim.jumper import Trajectory, settings_line, simulate
from pipeline.sim.outcome import Outcome
from pipeline.sim.spec import RunSpec

GEOMETRY_PERIOD = 2e-3  # [s] simulated time between logged 3D frames (OUR CHOICE: display only)
CONTACT_MARK = 1e-3  # [m] foot corners this close to the ground are drawn as contact points (display only)
OVERLAY_GAP = 3e-3  # [m] wire, pulleys, CoM and contacts are drawn this far in front of the links' front face
OPENING_SPEED = 0.2  # playback speed of the opening loop: lift-off to apex (~0.2 s simulated) in about a second


@dataclass(frozen=True)
class Plot:
    """One time-series panel: its entity, title and (name, colour, colour name) per curve."""

    entity: str
    title: str
    series: tuple[tuple[str, tuple[int, int, int], str], ...]
    widths: tuple[float, ...] | None = None  # [ui points] per curve; None: LINE_WIDTH each

    @property
    def view_name(self) -> str:
        """The title with each curve's colour: the legend, kept off the curves."""
        return f"{self.title}: " + ", ".join(f"{name} ({colour})" for name, _, colour in self.series)


# heel and toe often coincide: the heel is a wide light band under the thin toe line, so both stay visible
HEIGHT = Plot("plots/height", "height [mm]", (("heel", (240, 170, 90), "wide orange band"),
                                              ("toe", (40, 120, 200), "blue"), ("CoM", (60, 60, 60), "dark grey"),
                                              ("threshold", (200, 60, 60), "red")), widths=(6.0, 1.5, 1.5, 1.5))
ANGLES = Plot("plots/joint_angles", "joint angles [deg]",
              (("hip", (230, 25, 75), "red"), ("knee", (60, 180, 75), "green"), ("ankle", (0, 130, 200), "blue"),
               ("trunk psi", (120, 120, 120), "grey")))
TENSION = Plot("plots/wire/tension", "wire tension [N]", (("tension", TAUT, "orange"),))
TRAVEL = Plot("plots/wire/travel", "wire travel [mm]", (("travel L0 - L", (120, 60, 160), "purple"),))
CONTACT = Plot("plots/contact", "contact (0/1)", (("foot", (40, 200, 60), "green"), ("body", (230, 20, 20), "red")))
PLOTS = (HEIGHT, ANGLES, TENSION, TRAVEL, CONTACT)

VIEW_FOV_Y = np.radians(55.0)  # the Rerun viewer's default vertical field of view (its 3D eye)
VIEW_ASPECT = 1.5  # width / height of the jump layout's 3D view at a common window size (framing only)
FRAME_MARGIN = 0.04  # [m] free space around the robot's motion in the 3D view and beyond the ground's ends
GROUND_THICKNESS = 0.01  # [m] thick enough to read as ground in a side view
ROBOT_MARGIN = 0.02  # [m] around the robot in the tracked 3D view
VIEW_CENTRE = "world/view_centre"  # the middle of the box around the links, which the 3D view's eye follows
OUTCOME_LABEL = 16  # columns of the label in `describe`'s block



# ----- geometry -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Kinematics:
    """World (x, z) geometry [m] of m states, each array (m, ..., 2) unless said."""

    link_origin: np.ndarray  # (m, 4, 2) every link frame's origin
    wire: np.ndarray  # (m, points, 2) the wire's path, actuator to foot
    heel: np.ndarray
    toe: np.ndarray
    com: np.ndarray  # the whole robot's centre of mass
    foot_corners: np.ndarray  # (m, 4, 2) the foot box's corners
    body_low: np.ndarray  # the lowest corner of the links above the foot
    robot_lo: np.ndarray  # the lower-left corner of the box around all links
    robot_hi: np.ndarray  # its upper-right corner
    link_angle: np.ndarray  # (m, 4) every link's absolute angle [rad]

    def drawn(self) -> np.ndarray:
        """(n, 2) every point the 3D view draws, over all states."""
        return np.concatenate([a.reshape(-1, 2) for a in (self.link_origin, self.wire, self.foot_corners, self.com)])


def kinematics(robot: Robot, wire: Wire, qs: Sequence[Sequence[float]]) -> Kinematics:
    """The geometry of the states `qs`: link frames, the wire, heel, toe, CoM, the foot's and the body's corners."""
    q = np.asarray(qs, dtype=float).reshape(-1, 6)
    place = robot.place(q)
    corners, link_of = robot.corners(place)
    body = corners[:, link_of != 3]
    geometry = {
        "link_origin": place.shift, "wire": wire.world_points(place),
        "heel": robot.points(place, 3, robot.heel)[:, 0], "toe": robot.points(place, 3, robot.toe)[:, 0],
        "com": robot.coms(place), "foot_corners": robot.points(place, 3, box_corners(*robot.links[3].boxes[0])),
        "body_low": body[np.arange(len(q)), np.argmin(body.imag, axis=1)],
        "robot_lo": corners.real.min(axis=1) + 1j * corners.imag.min(axis=1),
        "robot_hi": corners.real.max(axis=1) + 1j * corners.imag.max(axis=1),
    }
    xz = {name: np.stack([value.real, value.imag], axis=-1) for name, value in geometry.items()}
    return Kinematics(**xz, link_angle=robot.link_angles(q))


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


def outcome_items(block: str) -> list[str]:
    """The outcome block of `describe` (a label in its first OUTCOME_LABEL columns, continuation lines
    indented) as markdown list items that wrap at words in a narrow panel."""
    items: list[list[str]] = []
    for line in block.splitlines():
        label, value = line[:OUTCOME_LABEL].strip(), line[OUTCOME_LABEL:].strip()
        if label or not items:
            items.append([f"**{label}**" if label else "", value])
        else:
            items[-1].append(value)
    return [f"- {' '.join(part for part in item if part)}" for item in items]


def jump_markdown(design: DesignConfig, settings: str, outcome: Outcome, threshold_mm: float,
                  energy_consistent: bool) -> str:
    """The outcome first and in full (the panel opens on it), then the design and the settings."""
    d = design
    return "\n".join([
        f"# Jump: {outcome.category}",
        "",
        *outcome_items(describe(outcome, threshold_mm, energy_consistent)),
        "",
        "## Design",
        "",
        "| pulley (Sigma0, theta = 0) | mm |",
        "|---|---|",
        f"| x_h (thigh pulley P1a) | {d.x_h:g} |",
        f"| y_h (thigh pulley P1a) | {d.y_h:g} |",
        f"| x_k (shank pulley P2a) | {d.x_k:g} |",
        f"| y_k (shank pulley P2a) | {d.y_k:g} |",
        "",
        f"**Settings:** {settings}",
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


def jump_frame(geo: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) world (x, z) corners [m] of everything the 3D view draws over the whole run, with a margin."""
    points = geo.drawn()
    lo = np.minimum(points.min(axis=0), (np.inf, 0.0)) - FRAME_MARGIN
    hi = points.max(axis=0) + FRAME_MARGIN
    return lo, hi


def side_eye(lo: np.ndarray, hi: np.ndarray, tracking: str | None = None) -> rrb.EyeControls3D:
    """A camera on the -y side (the links' front) looking along +y at the middle of the box (lo, hi) in the
    x-z plane, far enough back that the whole box fits the view: a side view at the robot's scale. With
    `tracking` (an entity) the eye follows that entity as it moves."""
    centre, size = (lo + hi) / 2, hi - lo
    half = np.tan(VIEW_FOV_Y / 2)
    distance = max(size[1] / (2 * half), size[0] / (2 * half * VIEW_ASPECT))
    return rrb.EyeControls3D(position=(centre[0], -distance, centre[1]), look_target=(centre[0], 0.0, centre[1]),
                             eye_up=(0.0, 0.0, 1.0), tracking_entity=tracking)


def robot_box(scene: JumpScene, start: float) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) world (x, z) [m] of a box as large as the robot's largest extent over the run, with a margin,
    centred on the robot at `start`: the tracked view's frame, in which the robot fills most of the height."""
    lo, hi = scene.geo.robot_lo, scene.geo.robot_hi
    half = (hi - lo).max(axis=0) / 2 + ROBOT_MARGIN
    k = int(np.searchsorted(scene.t, start))
    centre = (lo[k] + hi[k]) / 2
    return centre - half, centre + half


def opening(scene: JumpScene, outcome: Outcome) -> tuple[float, float]:
    """[s] the part of the run the viewer opens on: lift-off to apex, or the crouch to the highest CoM
    without a lift-off (the whole run if that is a single state)."""
    events = {e.kind: e for e in jump_events(scene.t, scene.geo.com[:, 1], outcome)}
    start = events[LIFTOFF].t if LIFTOFF in events else events[CROUCH].t
    end = events[APEX].t
    return (start, end) if end > start else (float(scene.t[0]), float(scene.t[-1]))


def style(rec: rr.RecordingStream, plot: Plot, **kwargs: object) -> None:
    series_style(rec, plot.entity, [name for name, _, _ in plot.series], [c for _, c, _ in plot.series],
                 plot.widths, **kwargs)


def jump_blueprint(eye: rrb.EyeControls3D, start: float, end: float) -> rrb.Blueprint:
    """The layout: the side view and text panels left, the plots right (legends hidden: `Plot.view_name`),
    playing `start`..`end` [s] in a loop, side panels collapsed."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(origin="world", name="robot, side view [m]: x forward, z up", eye_controls=eye),
                rrb.Tabs(rrb.TextDocumentView(origin="info/jump", name="outcome and design"),
                         rrb.TextDocumentView(origin="info/key", name="3D view key")),
                row_shares=[3, 2],
            ),
            rrb.Vertical(*(rrb.TimeSeriesView(origin=p.entity, name=p.view_name,
                                              plot_legend=rrb.PlotLegend(visible=False)) for p in PLOTS)),
            column_shares=[3, 2],
        ),
        # collapsed: the expanded panel of the 0.46 viewer replaces a loop selection it draws before this one
        # is applied with the whole run (docs/recordings.md)
        rrb.TimePanel(state="collapsed", timeline="sim_time", loop_mode="selection", playback_speed=OPENING_SPEED,
                      time_selection=rrb.components.AbsoluteTimeRange(min=round(start * 1e9), max=round(end * 1e9))),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


def jump_recording_id(design: DesignConfig, settings: str) -> str:
    """Deterministic, and distinct per design and settings: the viewer merges files that share an id."""
    d = design
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/jump/{d.x_h!r}/{d.y_h!r}/{d.x_k!r}/{d.y_k!r}/{settings}"))


@dataclass(frozen=True)
class JumpScene:
    """What the 3D view of one recorded jump draws, computed once from its trajectory: the single-jump
    recording and the side-by-side ensemble recording (`pipeline.outputs.recordings.members`) share it."""

    robot: Robot
    wire: Wire
    t: np.ndarray  # [s] the m state times (`Trajectory.states`)
    qs: np.ndarray  # (m, 6) the states
    taut: np.ndarray  # (m,) a step pulls from this state
    geo: Kinematics  # of the states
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
    t, qs, taut = traj.states()  # m = n + 1 states (n after a blow-up)
    m = len(t)
    geo = kinematics(robot, wire, qs)
    foot_contact = np.asarray(traj.foot_contact, dtype=bool)
    body_contact = np.asarray(traj.body_contact, dtype=bool)
    after = np.minimum(np.arange(n) + 1, m - 1)  # the state each step's contact flags describe
    t_after = t[1:] if m > n else t + traj.dt  # [s] the time of the state each step's flags describe
    # contact markers: foot-box corners on the ground while the foot touches, the body's lowest corner
    heights = geo.foot_corners[after, :, 1]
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
    wire_ends = (wire.p0a, wire.p1a, wire.p2a, wire.p3a)
    for k, name in enumerate(LINKS):
        link = robot.links[k]
        entity = f"{root}/robot/{name}"
        label = {} if link_label is None else {"labels": [link_label] * len(link.boxes), "show_labels": False}
        rec.log(entity, rr.Boxes3D(centers=[_local(robot, k, c) for c, _, _ in link.boxes],
                                   half_sizes=[(sx / 2, link.depth / 2, sy / 2) for _, sx, sy in link.boxes],
                                   colors=[colors[name]], fill_mode="solid", **label), static=True)
        rec.send_columns(entity, indexes=at_rows, columns=rr.Transform3D.columns(
            translation=_xz(geo.link_origin[rows, k]), quaternion=_quat_xz(geo.link_angle[rows, k])))
        rec.log(f"{entity}/P{k}a", rr.Points3D([_local(robot, k, wire_ends[k], front)], radii=[0.004],
                                               colors=[(30, 30, 30)], labels=[f"P{k}a"],
                                               show_labels=False), static=True)

    rec.send_columns(f"{root}/wire", indexes=at_rows,
                     columns=rr.LineStrips3D.columns(strips=_xz(geo.wire[rows], front)))
    change = _changes(s.taut[rows])
    rec.send_columns(f"{root}/wire", indexes=[rr.TimeColumn("sim_time", duration=t[rows][change])],
                     columns=rr.LineStrips3D.columns(colors=[TAUT if v else SLACK for v in s.taut[rows][change]],
                                                     radii=np.full(len(change), 0.0012)))
    rec.log(f"{root}/com", rr.Points3D.from_fields(radii=[0.006], colors=[(0, 0, 0)], labels=["CoM"],
                                                   show_labels=False), static=True)
    rec.send_columns(f"{root}/com", indexes=at_rows,
                     columns=rr.Points3D.columns(positions=_xz(geo.com[rows], front)))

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
                         [geo.body_low[after[k]] for k in body_change if body_contact[k]]).reshape(-1, 2),
                         front)).partition(body_contact[body_change].astype(int)))


def write_jump_recording(path: Path, spec: RunSpec, traj: Trajectory, outcome: Outcome, design: DesignConfig,
                         geometry_period: float = GEOMETRY_PERIOD) -> Path:
    """Write the recording of run `spec` (its trajectory `traj` and `outcome`, the design as the sweep
    names it) atomically to `path`; returns `path`."""
    robot, wire = spec.robot, spec.wire()
    settings, threshold_mm = settings_line(spec), spec.limits.height_threshold / MM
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
        centre = (scene.geo.robot_lo[scene.rows] + scene.geo.robot_hi[scene.rows]) / 2
        rec.log(VIEW_CENTRE, rr.Points3D.from_fields(radii=[0.0], colors=[(0, 0, 0, 0)]), static=True)
        rec.send_columns(VIEW_CENTRE, indexes=[rr.TimeColumn("sim_time", duration=scene.t[scene.rows])],
                         columns=rr.Points3D.columns(positions=_xz(centre)))
        about = jump_markdown(design, settings, outcome, threshold_mm, spec.tendon == TendonModel.wire)
        rec.log("info/jump", rr.TextDocument(about, media_type=rr.MediaType.MARKDOWN), static=True)
        rec.log("info/key", rr.TextDocument(view_key(threshold_mm), media_type=rr.MediaType.MARKDOWN), static=True)

        style(rec, HEIGHT)
        scalars(rec, HEIGHT.entity, t, np.column_stack(
            [geo.heel[:, 1] / MM, geo.toe[:, 1] / MM, geo.com[:, 1] / MM, np.full(m, float(threshold_mm))]))
        style(rec, ANGLES)
        scalars(rec, ANGLES.entity, t, np.degrees(qs[:, [3, 4, 5, 2]]))
        style(rec, TENSION)
        scalars(rec, TENSION.entity, t[:n], tension)
        style(rec, TRAVEL)
        scalars(rec, TRAVEL.entity, t, travel)
        flags = np.column_stack([foot_contact, body_contact]).astype(float)
        change = np.unique(np.r_[_changes(flags), n - 1])
        style(rec, CONTACT, interpolation_mode="stepafter")
        scalars(rec, CONTACT.entity, scene.t_after[change], flags[change])

    name = f"jump ({design.x_h:g}, {design.y_h:g}, {design.x_k:g}, {design.y_k:g}) mm: {outcome.category}"
    start, end = opening(scene, outcome)
    blueprint = jump_blueprint(side_eye(*robot_box(scene, start), tracking=VIEW_CENTRE), start, end)
    return write_recording(path, jump_recording_id(design, settings), name, blueprint, fill)


def record_design(spec: RunSpec, design: DesignConfig, path: Path) -> tuple[Path, Outcome]:
    """Simulate one design with its trajectory and write its recording to `path`; ValueError if the design
    is not simulated (degenerate geometry)."""
    run = spec.with_design(design)
    outcome, traj = simulate(run, record=True)
    if traj is None:
        raise ValueError(f"{outcome.category} ({outcome.stop_reason}), not simulated: nothing to replay")
    return write_jump_recording(path, run, traj, outcome, design), outcome
