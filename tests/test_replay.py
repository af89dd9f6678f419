"""Rerun recordings, the filmstrip and the viewer launcher: read back what was written and check it against
the simulation it came from."""

from __future__ import annotations

import itertools
import os
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from PIL import Image
from rerun.chunk import RrdReader

from pipeline import view
from pipeline.model.design import design_points
from pipeline.model.robot import LINKS, MM, build_robot
from pipeline.model.tendon import Wire
from pipeline.outputs.events import jump_events
from pipeline.outputs.figures.filmstrip import film_frames, filmstrip_png
from pipeline.outputs.palette import CATEGORY_COLOR_NAMES, CATEGORY_COLORS, PAPER_MEAN, TAUT, cluster_color
from pipeline.outputs.recordings.jump import (
    CONTACT_MARK,
    FRAME_MARGIN,
    GEOMETRY_PERIOD,
    PLOTS,
    VIEW_ASPECT,
    VIEW_CENTRE,
    VIEW_FOV_Y,
    jump_recording_id,
    kinematics,
    write_jump_recording,
)
from pipeline.sim.describe import describe
from pipeline.sim.jumper import settings_line, simulate
from pipeline.sim.outcome import FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, Outcome
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep.overview import (
    LABEL_CLEARANCE,
    NO_SUCCESS,
    OTHER_RADIUS,
    SUCCESS_RADIUS,
    write_overview_recording,
)
from tests.conftest import jump_config
from tests.test_plots import delta_e

MB = 1_000_000
# The designs below were picked for their outcome (cluster 4 falls, SUCCESS_DESIGN succeeds) at mu 0.5, which
# pybullet used whatever sim.friction said until the friction fix; at the default 0.8 neither does.
PICKED_AT = "sim.friction=0.5"


class Jump:
    """One simulated design and its recording, read back."""

    def __init__(self, path: Path, *overrides: str):
        self.cfg = jump_config(PICKED_AT, *overrides)
        self.outcome, self.traj = simulate(run_spec(self.cfg), record=True)
        self.robot = build_robot(self.cfg.robot)
        self.wire = Wire(self.robot, *design_points(self.cfg.design))
        self.path = write_jump_recording(path, run_spec(self.cfg), self.traj, self.outcome, self.cfg.design)
        self.reader = RrdReader(self.path)
        self.chunks = defaultdict(list)
        for chunk in self.reader.stream().to_chunks():
            self.chunks[chunk.entity_path].append(chunk)

    def static(self, entity: str, component: str) -> list:
        values = [c.to_record_batch().column(component).to_pylist()[-1] for c in self.chunks[entity]
                  if c.is_static and component in c.to_record_batch().schema.names]
        assert len(values) == 1, (entity, component)
        return values[0]

    def temporal(self, entity: str, component: str) -> tuple[np.ndarray, list]:
        """(sim_time [s], one list of instances per row) of `component`, over all temporal chunks."""
        times, rows = [], []
        for c in self.chunks[entity]:
            batch = c.to_record_batch()
            if c.is_static or component not in batch.schema.names:
                continue
            times.extend(batch.column("sim_time").cast("int64").to_pylist())
            rows.extend(batch.column(component).to_pylist())
        order = np.argsort(times, kind="stable")
        return np.asarray(times, dtype=float)[order] * 1e-9, [rows[i] for i in order]


@pytest.fixture(scope="module")
def jump(tmp_path_factory) -> Jump:
    """The default design (the paper's Cluster 1 mean): lifts off, too low, stops at touch-down."""
    return Jump(tmp_path_factory.mktemp("jump") / "cluster1.rrd")


@pytest.fixture(scope="module")
def fall(tmp_path_factory) -> Jump:
    """Cluster 4's mean under the wire model falls (the trunk or a leg link touches the ground)."""
    return Jump(tmp_path_factory.mktemp("fall") / "cluster4.rrd", "design=cluster4")


SUCCESS_DESIGN = ("design.x_h=30", "design.y_h=-95", "design.x_k=-15", "design.y_k=-208.75")  # on the smoke grid


@pytest.fixture(scope="module")
def win(tmp_path_factory) -> Jump:
    """A design of the smoke grid that succeeds at the defaults: lifts off above 200 mm, lands, settles."""
    return Jump(tmp_path_factory.mktemp("win") / "success.rrd", *SUCCESS_DESIGN)


def state_times(j: Jump) -> np.ndarray:
    """The n + 1 state times: the Trajectory's rows and the final post-step state at t_end."""
    return np.r_[j.traj.t, j.traj.t_end]


def rgba(color: tuple[int, ...]) -> int:
    return int.from_bytes(bytes([*color[:3], color[3] if len(color) > 3 else 255]), "big")


def rotate(quat: list[float], v: np.ndarray) -> np.ndarray:
    x, y, z, w = quat
    u = np.array([x, y, z])
    return v + 2 * np.cross(u, np.cross(u, v) + w * v)


def test_file_store_and_entities(jump):
    assert jump.outcome.category == TOO_LOW and jump.outcome.lifted_off  # the scenario the other tests assume
    assert jump.path.exists() and not jump.path.with_suffix(".rrd.tmp").exists()
    assert jump.path.stat().st_size < MB
    (store,) = jump.reader.recordings()
    assert store.application_id == "jumpwire"
    settings = settings_line(run_spec(jump.cfg))
    assert store.recording_id == jump_recording_id(jump.cfg.design, settings)  # deterministic ...
    assert jump_recording_id(jump.cfg.design, settings + " ") != store.recording_id  # ... and not shared
    assert len(jump.reader.blueprints()) == 1
    expected = {"/world/ground", "/world/threshold", "/world/wire", "/world/com", "/world/contact/body",
                "/world/robot/foot/contact", "/plots/height", "/plots/joint_angles", "/plots/wire/tension",
                "/plots/wire/travel", "/plots/contact", "/info/jump"}
    expected |= {f"/world/robot/{name}" for name in LINKS}
    expected |= {f"/world/robot/{name}/P{k}a" for k, name in enumerate(LINKS)}
    assert expected <= set(jump.chunks)
    text = jump.static("/info/jump", "TextDocument:text")[0]
    assert jump.outcome.category in text and "x_h (thigh pulley P1a) | 25.7" in text and "dt 1 ms" in text


def blueprint_components(path: Path) -> dict[str, dict[str, list]]:
    """Entity -> component -> its (last) value, over the file's blueprint store."""
    reader = RrdReader(path)
    (store,) = reader.blueprints()
    out: dict[str, dict[str, list]] = defaultdict(dict)
    for chunk in reader.stream(store=store).to_chunks():
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if ":" in name:
                out[chunk.entity_path][name] = batch.column(name).to_pylist()[-1]
    return out


def view_origins(path: Path) -> dict[str, str]:
    """Each view's space origin -> its class ("3D", "TextDocument", ...)."""
    return {c["ViewBlueprint:space_origin"][0]: c["ViewBlueprint:class_identifier"][0]
            for c in blueprint_components(path).values() if "ViewBlueprint:space_origin" in c}


@pytest.mark.parametrize("name", ["jump", "fall", "win"])
def test_3d_view_is_a_side_view_following_the_robot_which_fills_most_of_it(name, request):
    """The eye looks along +y (the depth axis) from the links' front and follows the middle of the box around
    the links (`world/view_centre`), from just far enough that the robot at its largest fits: at its tallest
    it fills most of the view's height, and never less than half of it in the opening loop (lift-off to apex),
    where its legs fold."""
    j = request.getfixturevalue(name)
    (eye,) = [c for c in blueprint_components(j.path).values() if "EyeControls3D:position" in c]
    position, target = np.array(eye["EyeControls3D:position"][0]), np.array(eye["EyeControls3D:look_target"][0])
    assert eye["EyeControls3D:eye_up"][0] == [0.0, 0.0, 1.0]
    assert eye["EyeControls3D:tracking_entity"] == [VIEW_CENTRE]
    assert target[1] == 0 and position[1] < 0 and np.allclose(position[[0, 2]], target[[0, 2]])
    _, qs, _ = j.traj.states()
    geo = kinematics(j.robot, j.wire, qs)
    lo, hi = geo.robot_lo, geo.robot_hi
    times, centres = j.temporal(f"/{VIEW_CENTRE}", "Points3D:positions")
    rows = np.searchsorted(state_times(j), times - 1e-12)
    np.testing.assert_allclose(np.asarray(centres)[:, 0, [0, 2]], (lo[rows] + hi[rows]) / 2, atol=1e-12)
    start, apex = flight(j)
    k = int(np.searchsorted(state_times(j), start - 1e-12))
    assert np.allclose(target[[0, 2]], (lo[k] + hi[k]) / 2)  # the eye starts on the robot at lift-off
    half_z = -position[1] * np.tan(VIEW_FOV_Y / 2)  # visible half-height at the robot's plane
    size = hi - lo
    assert (size[:, 1] / 2 <= half_z * (1 - 0.05)).all()  # the robot at its tallest fits, with a margin
    assert (size[:, 0] / 2 <= half_z * VIEW_ASPECT).all()
    loop = (state_times(j) >= start) & (state_times(j) <= apex)
    fill = size[loop, 1] / (2 * half_z)
    assert fill.max() > 0.85 and fill.min() > 0.5, (fill.min(), fill.max())  # the legs fold in flight
    assert view_origins(j.path) == {"world": "3D", "info/jump": "TextDocument", "info/key": "TextDocument",
                                    "plots/height": "TimeSeries", "plots/joint_angles": "TimeSeries",
                                    "plots/wire/tension": "TimeSeries", "plots/wire/travel": "TimeSeries",
                                    "plots/contact": "TimeSeries"}


def test_height_plot_tells_heel_from_toe(jump):
    """Heel and toe often coincide: the heel is a wide light band under the thin toe line (drawn after it), so
    where they overlap both show, and the title says so."""
    names = jump.static("/plots/height", "SeriesLines:names")
    widths = jump.static("/plots/height", "SeriesLines:widths")
    colors = jump.static("/plots/height", "SeriesLines:colors")
    heel, toe = names.index("heel"), names.index("toe")
    assert heel < toe and widths[heel] >= 3 * widths[toe]
    unpacked = [tuple(c.to_bytes(4, "big")[:3]) for c in colors]
    assert delta_e(unpacked[heel], unpacked[toe]) >= 30
    title = [c["ViewBlueprint:display_name"][0] for c in blueprint_components(jump.path).values()
             if c.get("ViewBlueprint:space_origin") == ["plots/height"]][0]
    assert "heel (wide orange band), toe (blue)" in title


@pytest.mark.parametrize("name", ["jump", "fall", "win"])
def test_outcome_panel_leads_with_the_whole_outcome(name, request):
    """The panel opens on the outcome, every line of `python -m pipeline.jump`'s block in full, then the design
    and the settings; the 3D view's key is a second tab."""
    j = request.getfixturevalue(name)
    text = j.static("/info/jump", "TextDocument:text")[0]
    lines = text.splitlines()
    assert lines[0] == f"# Jump: {j.outcome.category}"
    block = describe(j.outcome, j.cfg.outcome.height_threshold, True)
    items = [line for line in lines if line.startswith("- ")]
    assert len(items) == sum(1 for line in block.splitlines() if line[:16].strip())  # one item per label
    assert " ".join(" ".join(i[2:] for i in items).replace("**", "").split()) == " ".join(block.split())
    assert text.index(items[-1]) < text.index("## Design") < text.index("**Settings:**")
    tabs = [c for c in blueprint_components(j.path).values() if c.get("ViewBlueprint:space_origin") == ["info/jump"]]
    assert tabs[0]["ViewBlueprint:display_name"] == ["outcome and design"]


def flight(j: Jump) -> tuple[float, float]:
    """[s] lift-off and the apex, found from the recording's own plot: the highest logged CoM between lift-off
    and touch-down (or the end)."""
    times, rows = j.temporal("/plots/height", "Scalars:scalars")
    com = np.asarray(rows)[:, 2]
    end = j.outcome.t_touchdown if j.outcome.touched_down else times[-1]
    inside = (times >= j.outcome.t_liftoff - 1e-9) & (times <= end + 1e-9)
    return j.outcome.t_liftoff, float(times[inside][np.argmax(com[inside])])


@pytest.mark.parametrize("name", ["jump", "fall", "win"])
def test_recording_opens_playing_liftoff_to_apex(name, request):
    """The viewer opens on the jump, not on the robot standing at the end: the time panel's loop selection is
    lift-off to apex, looping, collapsed (the 0.46 viewer's expanded panel would replace it; docs)."""
    j = request.getfixturevalue(name)
    assert j.outcome.lifted_off
    (panel,) = [c for e, c in blueprint_components(j.path).items() if e.endswith("time_panel")]
    start, apex = flight(j)
    assert panel["TimePanelBlueprint:time_selection"][0] == {"min": round(start * 1e9), "max": round(apex * 1e9)}
    assert start < apex < j.outcome.t_end
    assert panel["TimePanelBlueprint:timeline"] == ["sim_time"]
    assert panel["TimePanelBlueprint:loop_mode"] == [2]  # LoopMode.Selection
    assert panel["TimePanelBlueprint:state"] == [2]  # PanelState.Collapsed
    _, rows = j.temporal("/plots/height", "Scalars:scalars")
    assert max(r[2] for r in rows) >= abs(rows[0][2])  # the apex is above the crouch, not a standing frame


def test_plot_legends_are_off_the_curves_and_titles_name_the_colours(jump):
    """No legend over the curves: each plot hides its legend and its title says which colour is which curve,
    for the names and colours the file holds."""
    components = blueprint_components(jump.path)
    views = {c["ViewBlueprint:space_origin"][0]: path for path, c in components.items()
             if c.get("ViewBlueprint:class_identifier") == ["TimeSeries"]}
    assert set(views) == {p.entity for p in PLOTS}
    for plot in PLOTS:
        assert components[f"{views[plot.entity]}/PlotLegend"]["PlotLegend:visible"] == [False]
        title = components[views[plot.entity]]["ViewBlueprint:display_name"][0]
        names = jump.static(f"/{plot.entity}", "SeriesLines:names")
        colors = jump.static(f"/{plot.entity}", "SeriesLines:colors")
        assert len(names) == len(plot.series)
        for (name, rgb, colour), logged_name, logged in zip(plot.series, names, colors, strict=True):
            assert logged_name == name and logged == rgba(rgb)
            assert f"{name} ({colour})" in title, (title, name)


def test_ground_is_at_the_robots_scale_and_labels_do_not_cover_the_links(jump):
    _, qs, _ = jump.traj.states()
    geo = kinematics(jump.robot, jump.wire, qs)
    xs = geo.drawn()[:, 0]
    (centre,) = jump.static("/world/ground", "Boxes3D:centers")
    (half,) = jump.static("/world/ground", "Boxes3D:half_sizes")
    assert centre[0] - half[0] == pytest.approx(xs.min() - FRAME_MARGIN, abs=1e-6)
    assert centre[0] + half[0] == pytest.approx(xs.max() + FRAME_MARGIN, abs=1e-6)
    assert half[1] < 0.02 and centre[2] + half[2] == pytest.approx(0.0, abs=1e-9)  # top face z = 0
    labelled = {"/world/com": "Points3D", "/world/threshold": "LineStrips3D", "/world/contact/body": "Points3D"}
    labelled |= {f"/world/robot/{name}/P{k}a": "Points3D" for k, name in enumerate(LINKS)}
    for entity, archetype in labelled.items():  # named on hover, not drawn over the robot
        assert jump.static(entity, f"{archetype}:show_labels") == [False], entity
        assert jump.static(entity, f"{archetype}:labels"), entity
    key = jump.static("/info/key", "TextDocument:text")[0]
    for mark in ("P0a", "P1a", "P2a", "P3a", "centre of mass", "foot corners", "fall", "200 mm", "ground"):
        assert mark in key


def test_trajectory_states_end_with_the_post_step_state(jump, fall):
    for j in (jump, fall):
        t, q, taut = j.traj.states()
        n = j.outcome.steps
        assert len(j.traj.t) == n and len(t) == len(q) == len(taut) == n + 1
        assert t[-1] == j.traj.t_end == j.outcome.t_end
        assert tuple(q[-1]) == j.traj.q_end and tuple(q[0]) == j.traj.q[0]
        assert list(taut[:n]) == [v > 0 for v in j.traj.tension] and not taut[-1]  # slack: lifted off


def test_series_have_one_row_per_state(jump):
    n = jump.outcome.steps
    for entity, width in (("/plots/height", 4), ("/plots/joint_angles", 4), ("/plots/wire/travel", 1)):
        times, rows = jump.temporal(entity, "Scalars:scalars")
        assert len(rows) == n + 1, entity
        assert {len(r) for r in rows} == {width}, entity
        np.testing.assert_allclose(times, state_times(jump), atol=1e-9)
    times, tension = jump.temporal("/plots/wire/tension", "Scalars:scalars")  # per step, at its start
    np.testing.assert_allclose(times, jump.traj.t, atol=1e-9)
    assert [r[0] for r in tension] == jump.traj.tension
    _, angles = jump.temporal("/plots/joint_angles", "Scalars:scalars")
    states = np.vstack([jump.traj.q, jump.traj.q_end])
    np.testing.assert_allclose(np.radians(angles), states[:, [3, 4, 5, 2]], rtol=1e-12)


@pytest.mark.parametrize("name, category", [("jump", TOO_LOW), ("fall", FELL), ("win", SUCCESS)])
def test_logged_heights_match_the_outcome(name, category, request):
    """The recording holds every state the outcome's maxima run over (the states after each step, the last
    one included) plus the crouch, where heel and toe are on the ground: the logged maxima are the outcome's
    max_heel, max_toe and max_com exactly, and their minimum is the jump height."""
    j = request.getfixturevalue(name)
    assert j.outcome.category == category
    _, rows = j.temporal("/plots/height", "Scalars:scalars")
    heights = np.asarray(rows)
    o = j.outcome
    assert len(heights) == o.steps + 1
    assert abs(heights[:, 0].max() - o.max_heel) <= 1e-9
    assert abs(heights[:, 1].max() - o.max_toe) <= 1e-9
    assert abs(heights[:, 2].max() - o.max_com) <= 1e-9
    assert abs(min(heights[:, 0].max(), heights[:, 1].max()) - o.height) <= 1e-9
    assert set(heights[:, 3]) == {j.cfg.outcome.height_threshold}
    assert abs(heights[0, 0]) < 1e-6 and abs(heights[0, 1]) < 1e-6  # the crouch: foot flat on the ground
    assert (o.height > j.cfg.outcome.height_threshold) == (category != TOO_LOW)


def test_wire_travel_and_colour(jump):
    times, travel = jump.temporal("/plots/wire/travel", "Scalars:scalars")
    lift = round(jump.outcome.t_liftoff / jump.cfg.sim.dt)  # the first state with the foot off the ground
    assert times[lift] == pytest.approx(jump.outcome.t_liftoff)
    assert travel[0][0] == pytest.approx(0.0, abs=1e-9)
    assert travel[lift][0] == pytest.approx(jump.outcome.wire_travel, abs=1e-9)
    colour_times, colours = jump.temporal("/world/wire", "LineStrips3D:colors")
    taut = int.from_bytes(bytes([*TAUT, 255]), "big")
    assert colours[0] == [taut] and colours[-1] != [taut] and len(colours) == 2  # pulls in stance, slack after
    assert colour_times[1] == pytest.approx(jump.outcome.t_liftoff, abs=GEOMETRY_PERIOD)


def test_link_poses_carry_the_wire_points(jump):
    """The links' transforms applied to the link-fixed P0a..P3a give the wire strip's points at every logged
    frame, and the foot box stands flat on the ground at t = 0: the 3D scene is the simulated robot."""
    n = len(jump.traj.t)
    states = state_times(jump)
    t_strip, strips = jump.temporal("/world/wire", "LineStrips3D:strips")
    periodic = states[np.arange(0, n + 1, round(GEOMETRY_PERIOD / jump.cfg.sim.dt))]
    contact_times = np.r_[jump.temporal("/world/robot/foot/contact", "Points3D:positions")[0],
                          jump.temporal("/world/contact/body", "Points3D:positions")[0]]
    expected = np.unique(np.r_[periodic, states[-1], contact_times].round(9))
    np.testing.assert_allclose(t_strip, expected, atol=1e-9)  # every 2 ms, the final state, contact changes
    frames = len(strips)
    assert frames < n and t_strip[-1] == pytest.approx(jump.outcome.t_end, abs=1e-12)
    for k, name in enumerate(LINKS):
        entity = f"/world/robot/{name}"
        t_tr, translation = jump.temporal(entity, "Transform3D:translation")
        _, quaternion = jump.temporal(entity, "Transform3D:quaternion")
        np.testing.assert_array_equal(t_tr, t_strip)
        local = np.asarray(jump.static(f"{entity}/P{k}a", "Points3D:positions")[0])
        for row in range(frames):
            world = np.asarray(translation[row][0]) + rotate(quaternion[row][0], local)
            np.testing.assert_allclose(world, strips[row][0][k], atol=2e-6)
    _, translation = jump.temporal("/world/robot/foot", "Transform3D:translation")
    _, quaternion = jump.temporal("/world/robot/foot", "Transform3D:quaternion")
    centre = np.asarray(jump.static("/world/robot/foot", "Boxes3D:centers")[0])
    half = np.asarray(jump.static("/world/robot/foot", "Boxes3D:half_sizes")[0])
    corners = [np.asarray(translation[0][0]) + rotate(quaternion[0][0], centre + half * np.array([sx, 0, sz]))
               for sx in (-1, 1) for sz in (-1, 1)]
    z = sorted(c[2] for c in corners)
    assert z[0] == pytest.approx(0.0, abs=1e-6) and z[1] == pytest.approx(0.0, abs=1e-6)
    assert z[2] == pytest.approx(jump.robot.links[3].boxes[0][1], abs=1e-6)  # 15 mm thick, flat


def pose_at(j: Jump, link: str, at: float) -> tuple[np.ndarray, list[float]]:
    """The link's logged (translation, quaternion) at exactly `at`: a contact marker has its own frame."""
    times, translation = j.temporal(f"/world/robot/{link}", "Transform3D:translation")
    _, quaternion = j.temporal(f"/world/robot/{link}", "Transform3D:quaternion")
    (row,) = np.flatnonzero(np.abs(times - at) < 1e-9)
    return np.asarray(translation[row][0]), quaternion[row][0]


def box_corners_world(j: Jump, link: str, at: float) -> np.ndarray:
    """World (x, z) corners of the link's boxes at `at`, from the logged boxes and transform."""
    origin, quat = pose_at(j, link, at)
    centres = j.static(f"/world/robot/{link}", "Boxes3D:centers")
    halves = j.static(f"/world/robot/{link}", "Boxes3D:half_sizes")
    return np.asarray([origin + rotate(quat, np.asarray(c) + np.asarray(h) * np.array([sx, 0, sz]))
                       for c, h in zip(centres, halves, strict=True) for sx in (-1, 1) for sz in (-1, 1)])[:, [0, 2]]


def test_contact_markers(jump, fall, win):
    dt = jump.cfg.sim.dt
    for j in (jump, win):
        times, foot = j.temporal("/world/robot/foot/contact", "Points3D:positions")
        assert len(foot[0]) == 2 and times[0] == pytest.approx(dt)  # heel and toe, after step 1
        off = [t for t, pts in zip(times, foot, strict=True) if not pts]
        assert off and off[0] == pytest.approx(j.outcome.t_liftoff)
        assert foot[-1]  # ends on the foot: touch-down (too_low) or landed (success)
        on = [t for t, pts in zip(times, foot, strict=True) if pts and t > j.outcome.t_liftoff]
        assert on[0] == pytest.approx(j.outcome.t_touchdown)
        _, body = j.temporal("/world/contact/body", "Points3D:positions")
        assert all(not pts for pts in body)
        # every marker sits on the foot corner it names, at the pose of the state it was found in: on the ground
        for at, pts in zip(times, foot, strict=True):
            origin, quat = pose_at(j, "foot", at)
            for p in pts:
                z = (origin + rotate(quat, np.asarray(p)))[2]
                assert -j.cfg.outcome.unstable_penetration * MM < z <= CONTACT_MARK + 1e-12, (at, z)
    assert win.outcome.landed_upright

    assert fall.outcome.category == FELL
    times, body = fall.temporal("/world/contact/body", "Points3D:positions")
    assert not body[0] and len(body[-1]) == 1 and times[-1] == pytest.approx(fall.outcome.t_end, abs=1e-12)
    marker = np.asarray(body[-1][0])
    assert abs(marker[2]) < jump.cfg.outcome.contact_distance * MM + 1e-3
    # the marker is the lowest corner of trunk (with actuator), thigh and shank in the final, fallen pose
    corners = np.vstack([box_corners_world(fall, link, times[-1]) for link in ("trunk", "thigh", "shank")])
    np.testing.assert_allclose(marker[[0, 2]], corners[corners[:, 1].argmin()], atol=1e-9)
    times, flags = fall.temporal("/plots/contact", "Scalars:scalars")
    assert flags[-1][1] == 1.0 and times[-1] == pytest.approx(fall.outcome.t_end, abs=1e-12)
    assert fall.static("/world/contact/body", "Points3D:labels") == ["body contact"]


def test_longest_run_stays_under_a_megabyte(tmp_path):
    """2000 steps: the whole `sim.max_time` at the default dt."""
    long = Jump(tmp_path / "long.rrd", "sim.early_stop=false")
    assert long.outcome.steps == round(long.cfg.sim.max_time / long.cfg.sim.dt) == 2000
    assert len(long.temporal("/plots/height", "Scalars:scalars")[1]) == 2001  # every state, the last included
    assert long.path.stat().st_size < MB


def test_recording_is_replaced_atomically(jump, tmp_path):
    path = tmp_path / "again.rrd"
    path.write_bytes(b"stale")
    j = jump
    write_jump_recording(path, run_spec(j.cfg), j.traj, j.outcome, j.cfg.design)
    assert path.read_bytes()[:4] != b"stal" and path.stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.rrd"]


def test_kinematics_match_the_robot(jump):
    geo = kinematics(jump.robot, jump.wire, jump.traj.q[:3])
    q = jump.traj.q[0]
    heel = jump.robot.world_point(q, 3, jump.robot.heel)
    assert geo.heel[0] == pytest.approx(heel)
    energy = jump.robot.mechanical_energy(q, jump.traj.qd[0], jump.cfg.sim.gravity)[1]
    assert geo.com[0][1] == pytest.approx(energy / (jump.robot.mass * jump.cfg.sim.gravity))


# ----- overview -------------------------------------------------------------------------------------------
def overview_frame() -> pd.DataFrame:
    rows = [  # x_h, y_h, x_k, y_k, category, cluster
        (0.0, -125.0, -15.0, -238.75, "degenerate_geometry", -1),
        (1.5, -125.0, -15.0, -238.75, "too_low", -1),
        (3.0, -120.0, -10.0, -238.75, "success", 1),
        (4.5, -110.0, -10.0, -237.25, "success", 1),
        (6.0, -110.0, -5.0, -237.25, "success", 2),
        (7.5, -100.0, 0.0, -235.75, "fell", -1),
        (9.0, -100.0, 5.0, -235.75, "fell", -1),
    ]
    df = pd.DataFrame(rows, columns=["x_h", "y_h", "x_k", "y_k", "category", "cluster"])
    df["design_id"] = np.arange(10, 10 + len(df))
    df["height"] = np.linspace(0, 300, len(df))
    return df


def read_points(path: Path, entity: str, timeline: str = "y_k_index") -> tuple[list[int], list[list]]:
    index, rows = [], []
    for chunk in RrdReader(path).stream().to_chunks():
        batch = chunk.to_record_batch()
        if chunk.entity_path == entity and not chunk.is_static and "Points3D:positions" in batch.schema.names:
            index.extend(batch.column(timeline).to_pylist())
            rows.extend(batch.column("Points3D:positions").to_pylist())
    return index, rows


def test_overview_points_per_category(tmp_path):
    df = overview_frame()
    means = {1: (25.7, -102.5, -5.6, -217.85), 2: (13.4, -97.2, -5.5, -220.85)}
    path = write_overview_recording(tmp_path / "overview.rrd", df, means, None)
    assert path.exists() and not path.with_suffix(".rrd.tmp").exists()
    entities = {c.entity_path for c in RrdReader(path).stream().to_chunks()}
    assert {"/designs/success", "/designs/fell", "/designs/too_low", "/designs/degenerate_geometry",
            "/clusters/cluster_1", "/clusters/cluster_2", "/paper/cluster_1", "/paper/cluster_2", "/axes",
            "/info/y_k"} <= entities
    assert not any(e.startswith(("/designs/no_liftoff", "/designs/unstable", "/clusters/cluster_-1"))
                   for e in entities)
    y_values = sorted(df["y_k"].unique())
    for cat, group in df.groupby("category"):
        index, rows = read_points(path, f"/designs/{cat}")
        assert index == list(range(len(y_values) + 1))  # a row at every slice, empty or not, and the opening one
        assert rows[-1] == rows[1]  # the slice with the most successes (2 of 3) again: the viewer opens there
        index, rows = index[:-1], rows[:-1]
        assert sum(len(r) for r in rows) == len(group)
        for i, y in enumerate(y_values):
            expect = group[group["y_k"] == y][["x_h", "y_h", "x_k"]].to_numpy().tolist()
            assert sorted(rows[i]) == sorted(expect), (cat, y)
    for c, size in ((1, 2), (2, 1)):
        _, rows = read_points(path, f"/clusters/cluster_{c}")
        assert sum(len(r) for r in rows[:-1]) == size


def test_overview_says_which_colour_is_which(tmp_path):
    df = overview_frame()
    path = write_overview_recording(tmp_path / "overview.rrd", df, {1: (25.7, -102.5, -5.6, -217.85)}, None)
    (legend,) = [c.to_record_batch().column("TextDocument:text").to_pylist()[-1][0]
                 for c in RrdReader(path).stream().to_chunks() if c.entity_path == "/info/legend"]
    rows = {line.split("`")[1]: line for line in legend.splitlines() if line.startswith("- **") and "`" in line}
    assert set(rows) - {"paper/cluster_<i>"} == set(df["category"])
    for cat, n in df["category"].value_counts().items():
        r, g, b = CATEGORY_COLORS[cat]
        count = f"{n} design{'s' if n != 1 else ''}"
        assert rows[cat] == f"- **{CATEGORY_COLOR_NAMES[cat]}** #{r:02x}{g:02x}{b:02x}: `{cat}`, {count}"
    assert "cluster 1, 2 designs" in legend and "cluster 2, 1 design\n" in legend and "Table 2 means (1," in legend
    assert view_origins(path) == {"/": "3D", "thigh_plane": "2D", "shank_plane": "2D", "info/y_k": "TextDocument",
                                  "info/legend": "TextDocument"}


def statics(path: Path) -> dict[str, dict[str, list]]:
    """Entity -> component -> its static value, over the recording's data store."""
    out: dict[str, dict[str, list]] = defaultdict(dict)
    for chunk in RrdReader(path).stream().to_chunks():
        if chunk.is_static:
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                if ":" in name:
                    out[chunk.entity_path][name] = batch.column(name).to_pylist()[-1]
    return out


def unpack(color: int) -> tuple[int, int, int, int]:
    return tuple(color.to_bytes(4, "big"))


def test_overview_opens_on_flat_views_where_successes_stand_out(tmp_path):
    """The default views are the two pulley planes, framed on the swept grid, holding only the successes (large,
    in cluster colours no category uses) and the paper's means labelled P1, P2; in 3D the successes are large
    and every other category small and dimmed, the cluster points hidden (their colours are the flat views')."""
    df = overview_frame()
    means = {1: (25.7, -102.5, -5.6, -217.85), 2: (13.4, -97.2, -5.5, -220.85)}
    path = write_overview_recording(tmp_path / "overview.rrd", df, means, None)
    data = statics(path)
    for plane, a, b in (("thigh", "x_h", "y_h"), ("shank", "x_k", "y_k")):
        for c in (1, 2):
            group = df[(df["category"] == SUCCESS) & (df["cluster"] == c)]
            entity = data[f"/{plane}_plane/cluster_{c}"]
            assert sorted(entity["Points2D:positions"]) == sorted((group[[a, b]].to_numpy() * [1, -1]).tolist())
            assert entity["Points2D:radii"] == [-SUCCESS_RADIUS]  # ui points
            assert unpack(entity["Points2D:colors"][0])[:3] == cluster_color(c)
            assert all(f"design {i}:" in text for i, text in zip(group["design_id"], entity["Points2D:labels"],
                                                                 strict=True))
        paper = data[f"/{plane}_plane/paper"]
        assert paper["Points2D:labels"] == ["P1", "P2"] and paper["Points2D:show_labels"] == [False]  # on hover
        assert unpack(paper["Points2D:colors"][0])[:3] == PAPER_MEAN
        # the names are written beside the means, clear of every success marker
        names = data[f"/{plane}_plane/paper_labels"]
        assert names["Points2D:labels"] == ["P1", "P2"] and names["Points2D:show_labels"] == [True]
        scale = max(np.ptp(df[a]), np.ptp(df[b]))
        successes = df.loc[df["category"] == SUCCESS, [a, b]].to_numpy() * [1, -1]
        at = np.array(names["Points2D:positions"])
        assert np.linalg.norm(at[:, None] - successes[None], axis=2).min() >= LABEL_CLEARANCE * scale
        assert np.linalg.norm(at - np.array(paper["Points2D:positions"]), axis=1).max() < 2 * LABEL_CLEARANCE * scale
        assert not any(e.startswith(f"/{plane}_plane/designs") for e in data)  # no failure clutters the planes
    assert data["/paper/cluster_1"]["Points3D:labels"] == ["P1"]
    assert data["/paper/cluster_1"]["Points3D:show_labels"] == [False]  # in 3D a label covers the successes
    success, fell = data["/designs/success"], data["/designs/fell"]
    assert success["Points3D:radii"] == [-SUCCESS_RADIUS] and fell["Points3D:radii"] == [-OTHER_RADIUS]
    assert 2.5 <= OTHER_RADIUS < SUCCESS_RADIUS  # large enough to show its colour
    # opaque: the viewer draws a translucent point darker (the fell orange read as brown)
    assert all(unpack(data[f"/designs/{c}"]["Points3D:colors"][0])[3] == 255 for c in set(df["category"]))
    shown = [unpack(data[f"/designs/{c}"]["Points3D:colors"][0])[:3] for c in set(df["category"])]
    assert min(delta_e(x, y) for x, y in itertools.combinations(shown, 2)) >= 30
    categories = [unpack(data[f"/designs/{c}"]["Points3D:colors"][0])[:3] for c in set(df["category"])]
    for c in (1, 2):
        logged = unpack(data[f"/clusters/cluster_{c}"]["Points3D:colors"][0])[:3]
        assert min(delta_e(logged, category) for category in categories) >= 30, (c, logged)

    components = blueprint_components(path)
    flat = {c["ViewBlueprint:space_origin"][0]: p for p, c in components.items()
            if c.get("ViewBlueprint:class_identifier") == ["2D"]}
    for plane, a, b in (("thigh", "x_h", "y_h"), ("shank", "x_k", "y_k")):
        bounds = components[f"{flat[f'{plane}_plane']}/VisualBounds2D"]["VisualBounds2D:range"][0]
        x_range, y_range = bounds["x_range"], bounds["y_range"]
        assert x_range[0] < df[a].min() and df[a].max() < x_range[1]  # every grid cell inside the frame
        assert y_range[0] < -df[b].max() and -df[b].min() < y_range[1]
        assert x_range[1] - x_range[0] < 1.5 * (df[a].max() - df[a].min())  # framed on the grid, not far out
    hidden = [p for p, c in components.items() if c.get("EntityBehavior:visible") == [False]]
    three_d = [p for p, c in components.items() if c.get("ViewBlueprint:class_identifier") == ["3D"]]
    assert len(three_d) == 2 and all(any(h.startswith(v) and "clusters" in h for h in hidden) for v in three_d)


def test_overview_labels_by_design_id(tmp_path):
    df = overview_frame().drop(columns="cluster")
    labels = pd.Series([7, 7, 8], index=pd.Index([12, 13, 14], name="design_id"), name="cluster")
    path = write_overview_recording(tmp_path / "overview.rrd", df, {}, labels)
    _, rows7 = read_points(path, "/clusters/cluster_7")
    _, rows8 = read_points(path, "/clusters/cluster_8")
    assert sorted(p for r in rows7[:-1] for p in r) == [[3.0, -120.0, -10.0], [4.5, -110.0, -10.0]]
    assert [p for r in rows8[:-1] for p in r] == [[6.0, -110.0, -5.0]]  # the last step: the opening slice again


def test_overview_opens_at_the_slice_with_most_successes_and_keeps_its_axes_apart(tmp_path):
    df = overview_frame()  # successes: one at y_k -238.75 (index 0), two at -237.25 (index 1)
    extra = df[df["category"] == SUCCESS].assign(y_k=-235.75, design_id=[20, 21, 22])
    for frame, start in ((df, 1), (pd.concat([df, extra], ignore_index=True), 2)):
        path = write_overview_recording(tmp_path / "overview.rrd", frame, {}, None)
        (panel,) = [c for e, c in blueprint_components(path).items() if e.endswith("time_panel")]
        assert panel["TimePanelBlueprint:timeline"] == ["y_k_index"]
        # the viewer opens at the timeline's last step: it shows the slice with the most successes
        y_k = np.sort(frame["y_k"].unique())
        index, rows = read_points(path, "/designs/success")
        opened = frame[(frame["category"] == SUCCESS) & (frame["y_k"] == y_k[start])][["x_h", "y_h", "x_k"]]
        assert sorted(rows[np.argmax(index)]) == sorted(opened.to_numpy().tolist())
        assert len(index) == len(y_k) + (start < len(y_k) - 1)  # repeated at the end unless it is the last
        texts = [c.to_record_batch().column("TextDocument:text").to_pylist()
                 for c in RrdReader(path).stream().to_chunks() if c.entity_path == "/info/y_k"]
        assert texts[0][-1][0].startswith(f"**y_k = {y_k[start]:g} mm** (index {start} of")
    components = blueprint_components(path)
    views = [c for c in components.values() if c.get("ViewBlueprint:class_identifier") == ["3D"]]
    assert all("x_h (red), y_h (green), x_k (blue) [mm]" in v["ViewBlueprint:display_name"][0] for v in views)
    assert statics(path)["/axes"]["Arrows3D:show_labels"] == [False]  # named by the view: no label on another
    (eye,) = {(tuple(c["EyeControls3D:position"][0]), tuple(c["EyeControls3D:look_target"][0]))
              for c in components.values() if "EyeControls3D:position" in c}
    look = np.subtract(eye[1], eye[0])
    look /= np.linalg.norm(look)
    span = np.ptp(frame[["x_h", "y_h", "x_k"]].to_numpy(), axis=0)
    drawn = [v * s - np.dot(v * s, look) * look for v, s in zip(np.eye(3), span, strict=True)]  # on screen
    for u, v in itertools.combinations(drawn, 2):
        angle = np.degrees(np.arccos(abs(np.dot(u, v)) / np.linalg.norm(u) / np.linalg.norm(v)))
        assert angle > 30, angle  # no two axes along one line


def test_overview_without_success_says_so(tmp_path):
    df = overview_frame()
    df = df[df["category"] != SUCCESS]
    df = pd.concat([df, df.tail(1).assign(y_k=-230.0, design_id=30)], ignore_index=True)  # three y_k slices
    path = write_overview_recording(tmp_path / "overview.rrd", df, {1: (25.7, -102.5, -5.6, -217.85)}, None)
    data = statics(path)
    for plane, b in (("thigh", "y_h"), ("shank", "y_k")):
        assert data[f"/{plane}_plane/no_success"]["Points2D:labels"] == [NO_SUCCESS]
        assert data[f"/{plane}_plane/no_success"]["Points2D:show_labels"] == [True]
        ((_, y),) = data[f"/{plane}_plane/no_success"]["Points2D:positions"]
        # drawn y = -b runs down the screen: the line sits in the box's lower part, away from the paper's means
        assert -(df[b].min() + df[b].max()) / 2 < y < -df[b].min()
    names = [c["ViewBlueprint:display_name"][0] for c in blueprint_components(path).values()
             if c.get("ViewBlueprint:class_identifier") in (["2D"], ["3D"])]
    assert len(names) == 4 and all("(no success)" in n for n in names)
    assert data["/info/legend"]["TextDocument:text"][0].startswith("**No success**")
    index, rows = read_points(path, "/designs/fell")  # opens on the middle of 3 slices, repeated at the end
    assert len(index) == 4 and sorted(rows[3]) == sorted(rows[1])
    assert "no_success" not in " ".join(statics(write_overview_recording(tmp_path / "ok.rrd", overview_frame(),
                                                                         {}, None)))


# ----- filmstrip ------------------------------------------------------------------------------------------
def com_heights(j: Jump) -> tuple[np.ndarray, np.ndarray]:
    """(state times [s], CoM height [m]) as the recording's height plot holds them (an independent path to
    the states the filmstrip places)."""
    times, rows = j.temporal("/plots/height", "Scalars:scalars")
    return times, np.asarray(rows)[:, 2] * MM


@pytest.mark.parametrize("name, frames", [
    ("win", ["crouch", "lift-off", "apex", "touch-down", "settled"]),
    ("fall", ["crouch", "lift-off", "apex", "touch-down", "fallen"]),
    ("jump", ["crouch", "lift-off", "apex", "touch-down / end (touchdown_below_threshold)"]),
])
def test_filmstrip_frames_are_the_events(name, frames, request):
    """The frames are the crouch, lift-off, the apex, touch-down and the last state, at the outcome's times
    (the apex: the highest CoM in flight), not evenly spaced states of a robot standing after landing."""
    j = request.getfixturevalue(name)
    times, com = com_heights(j)
    o = j.outcome
    chosen = film_frames(jump_events(times, com, o))
    assert [title for _, title in chosen] == frames
    at = [times[row] for row, _ in chosen]
    _, apex = flight(j)
    expected = list(dict.fromkeys([0.0, o.t_liftoff, apex, o.t_touchdown, o.t_end]))  # one frame per state
    np.testing.assert_allclose(at, expected, atol=1e-12)
    assert com[chosen[2][0]] == com.max() and com[chosen[2][0]] * 1e3 == pytest.approx(o.max_com, abs=1e-9)


def test_events_without_liftoff_or_touchdown():
    """A push that never leaves the ground: crouch, its highest CoM, the end; no lift-off, apex or touch-down."""
    stuck = replace(Outcome.not_simulated(NO_LIFTOFF, "no_liftoff_timeout"), t_end=0.4, steps=400)
    t = np.linspace(0.0, 0.4, 401)
    com = 0.1 + 0.02 * np.sin(np.pi * t / 0.4)
    events = jump_events(t, com, stuck)
    assert [(e.kind, e.label) for e in events] == [("crouch", "crouch"), ("apex", "highest CoM"),
                                                   ("end", "end (no_liftoff_timeout)")]
    assert [e.row for e in events] == [0, 200, 400]
    airborne = replace(stuck, category="unfinished", stop_reason="max_time", lifted_off=True, t_liftoff=0.1)
    events = jump_events(t, com, airborne)  # lifted off, never landed: the apex is sought from lift-off on
    assert [(e.kind, round(e.t, 9)) for e in events] == [("crouch", 0.0), ("lift-off", 0.1), ("apex", 0.2),
                                                         ("end", 0.4)]


def test_filmstrip_png(win, tmp_path):
    path = filmstrip_png(tmp_path / "strip.png", win.robot, win.wire, win.traj, win.outcome, "success",
                         threshold_mm=200.0)
    assert path.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["strip.png"]
    with Image.open(path) as img:
        assert img.format == "PNG"
        width, height = img.size
        pixels = np.asarray(img.convert("RGB")).reshape(-1, 3).astype(int)
    assert width > 2 * height and 600 < width < 3000 and 150 < height < 1000
    orange = np.abs(pixels - np.array(TAUT)).sum(axis=1) < 40  # the taut wire of the crouch frame
    assert orange.sum() > 50
    assert len(np.unique(pixels, axis=0)) > 50  # drawn, not blank


# ----- viewer launcher ------------------------------------------------------------------------------------
def test_view_finds_newest_overview_and_fails_cleanly(tmp_path, monkeypatch, capsys):
    old, new = tmp_path / "a" / "overview.rrd", tmp_path / "b" / "c" / "overview.rrd"
    for p in (old, new):
        p.parent.mkdir(parents=True)
        p.write_bytes(b"x")
    now = time.time()
    os.utime(old, (now, now))
    os.utime(new, (now - 100, now - 100))
    assert view.find_recording(str(tmp_path)) == old
    assert view.main([str(tmp_path / "missing")]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert view.main([str(tmp_path / "b" / "c" / "nothing-here")]) == 2
    capsys.readouterr()
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(view.sys, "platform", "linux")
    assert view.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no display") and err.count("\n") == 1 and str(old) in err
    assert f"`{view._shown(view.viewer())} --web-viewer " in err and "`rerun " not in err  # the venv's viewer


def test_no_empty_trajectory(jump, tmp_path):
    from pipeline.sim.jumper import Trajectory

    with pytest.raises(ValueError, match="empty"):
        write_jump_recording(tmp_path / "x.rrd", run_spec(jump.cfg), Trajectory(), jump.outcome, jump.cfg.design)
    assert not list(tmp_path.iterdir())


def test_view_default_is_the_newest_overview_of_outputs_and_multirun(tmp_path, monkeypatch, capsys):
    """`make view`: the newest overview.rrd below ./outputs and ./multirun (Hydra's run and sweep dirs), else
    below the repository's; none at all is one error line."""
    work, repo = tmp_path / "work", tmp_path / "repo"
    run = work / "outputs" / "2026-01-01" / "10-00-00_grid=smoke" / "overview.rrd"
    sweep = work / "multirun" / "2026-01-02" / "09-00-00" / "0_grid=smoke" / "overview.rrd"
    repo_run = repo / "outputs" / "x" / "overview.rrd"
    for p in (run, sweep, repo_run):
        p.parent.mkdir(parents=True)
        p.write_bytes(b"x")
    (sweep.parent / "overview.rrd.tmp").write_bytes(b"half")  # a recording still being written is no candidate
    now = time.time()
    os.utime(run, (now - 50, now - 50))
    os.utime(sweep, (now - 10, now - 10))
    os.utime(repo_run, (now, now))  # newer, but the working directory's runs come first
    monkeypatch.chdir(work)
    monkeypatch.setattr(view, "REPO", repo)
    assert view.find_recording(None).resolve() == sweep.resolve()
    os.utime(run, (now, now))
    assert view.find_recording(None).resolve() == run.resolve()
    monkeypatch.chdir(tmp_path)  # no outputs/ or multirun/ here: the repository's
    assert view.find_recording(None) == repo_run
    repo_run.unlink()
    assert view.main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: no overview.rrd under outputs/ or multirun/ or ") and err.count("\n") == 1
