"""The build kit of the shipped winner (`python -m pipeline.build +optimized=best`), read back file by file:
the DXF holes where the config puts them, the PDF's pages and its 50 mm ruler, the sheet's numbers from
conf/measured.yaml (and "not measured" for any other robot), and the URDF in pybullet and the MJCF in MuJoCo
jumping exactly as the project's own models do."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import mujoco
import pypdf
import pytest
from omegaconf import OmegaConf

from pipeline.build import about, check_inputs, load_measured, measured_for, specs_of
from pipeline.cli import UsageError, check, compose_config
from pipeline.cli.entry import help_text
from pipeline.config import BuildConfig
from pipeline.kit import kit_problem, write_kit
from pipeline.model.tendon import Wire
from pipeline.sim import jumper
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.engine.pybullet_engine import PyBulletEngine, pb
from pipeline.sim.jumper import Jumper, simulate

ROOT = Path(__file__).resolve().parents[1]
WINNER = ["+optimized=best"]
PT = 25.4 / 72  # [mm] per PDF point


def build_config(*overrides: str) -> BuildConfig:
    return OmegaConf.to_object(compose_config("build", list(overrides)))


@pytest.fixture(scope="module")
def kit(tmp_path_factory) -> Path:
    """best.yaml's kit as `python -m pipeline.build +optimized=best` writes it, in a process of its own."""
    out = tmp_path_factory.mktemp("kit")
    result = subprocess.run([sys.executable, "-m", "pipeline.build", *WINNER, f"hydra.run.dir={out}"],
                            capture_output=True, text=True, timeout=300, cwd=out,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert result.returncode == 0, result.stderr[-3000:]
    assert "p_success from conf/measured.yaml" in result.stdout
    return out


@pytest.fixture(scope="module")
def winner() -> BuildConfig:
    return build_config(*WINNER)


def test_the_kit_holds_every_file(kit):
    names = {str(p.relative_to(kit)) for p in kit.rglob("*") if p.is_file() and ".hydra" not in p.parts}
    assert names >= {"sheet.pdf", *(f"sheet_{n}.svg" for n in range(1, 7)), "jumpwire.urdf", "jumpwire.xml",
                     *(f"parts/{link}.dxf" for link in ("trunk", "thigh", "shank", "foot"))}


def expected_holes(cfg: BuildConfig) -> dict[str, dict[str, tuple[float, float]]]:
    """Every hole of every plate [mm] from its link's joint, straight from the config's numbers."""
    r, d = cfg.robot, cfg.design
    (_, hip), (_, knee), (_, ankle) = r.joints_mm()
    return {"trunk": {"hip": (0, 0), "P0a": (r.p0a[0], r.p0a[1] - hip)},
            "thigh": {"hip": (0, 0), "knee": (0, knee - hip), "P1a": (d.x_h, d.y_h - hip)},
            "shank": {"knee": (0, 0), "ankle": (0, ankle - knee), "P2a": (d.x_k, d.y_k - knee)},
            "foot": {"ankle": (0, 0), "P3a": tuple(r.p3a)}}


def test_dxf_holes_lie_within_a_hundredth_of_a_mm_of_the_config_inside_the_outline(kit, winner):
    diameters = {"hip": winner.kit.joint_hole, "knee": winner.kit.joint_hole, "ankle": winner.kit.joint_hole,
                 "P0a": winner.kit.wire_end_hole, "P1a": winner.kit.pulley_hole, "P2a": winner.kit.pulley_hole,
                 "P3a": winner.kit.wire_end_hole}
    for link, holes in expected_holes(winner).items():
        doc = ezdxf.readfile(kit / "parts" / f"{link}.dxf")
        assert doc.header["$INSUNITS"] == 4  # millimetres
        msp = doc.modelspace()
        circles = [(c.dxf.center.x, c.dxf.center.y, c.dxf.radius) for c in msp.query("CIRCLE")]
        assert len(circles) == len(holes), link
        (outline,) = msp.query("LWPOLYLINE")
        assert outline.closed and outline.dxf.layer == "CUT"
        corners = [(x, y) for x, y, *_ in outline.get_points()]
        for name, (x, y) in holes.items():
            cx, cy, radius = min(circles, key=lambda c: math.hypot(c[0] - x, c[1] - y))
            assert math.hypot(cx - x, cy - y) < 0.01, (link, name, (cx, cy), (x, y))
            assert radius == pytest.approx(diameters[name] / 2)
            # inside the convex outline, with at least the hole's radius of plate to every edge
            for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1], strict=True):
                inward = ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)) / math.hypot(bx - ax, by - ay)
                assert inward > radius, (link, name)


def red_lines(page: pypdf.PageObject) -> list[tuple[float, float, float, float]]:
    """The straight strokes in pure red (the ruler's colour) of a page, in PDF points."""
    number = r"(-?[\d.]+)"
    line = re.compile(rf"{number} {number} m\s+{number} {number} l\s+S")
    found = []
    for block in page.get_contents().get_data().decode("latin-1").split("Q"):  # each graphics state q ... Q
        strokes = [tuple(float(v) for v in m.groups()) for m in line.finditer(block)]
        if "1 0 0 RG" in block and strokes:
            assert " cm" not in block  # no transformation: the coordinates are the page's
            found += strokes
    return found


def test_pdf_has_a_page_per_sheet_on_a4_and_its_ruler_measures_50_mm(kit):
    pages = pypdf.PdfReader(kit / "sheet.pdf").pages
    assert len(pages) == len(list(kit.glob("sheet_*.svg"))) == 6  # the numbers, the crouch, four plates
    for page in pages:
        box = page.mediabox
        assert (float(box.width) * PT, float(box.height) * PT) == (pytest.approx(210, abs=0.01),
                                                                   pytest.approx(297, abs=0.01))
        lines = red_lines(page)
        x0, y0, x1, y1 = max(lines, key=lambda s: abs(s[2] - s[0]))
        assert y0 == y1 and abs(x1 - x0) * PT == pytest.approx(50.0, abs=0.01)
        ticks = sorted(round((s[0] - x0) * PT, 3) for s in lines if s[0] == s[2])
        assert ticks == [float(mm) for mm in range(0, 51, 5)]


def test_sheet_quotes_the_measured_p_of_best_yaml_and_the_supply_pressure(kit, winner):
    text = " ".join(pypdf.PdfReader(kit / "sheet.pdf").pages[0].extract_text().split())
    comment = (ROOT / "conf" / "optimized" / "best.yaml").read_text()
    for engine, label in (("MuJoCo", "mujoco"), ("pybullet", "pybullet"), ("ODE", "ode"), ("Drake", "drake")):
        p, low, high = re.search(rf"([\d.]+) \[([\d.]+), ([\d.]+)\] in {engine}", comment).groups()
        assert f"{label}: " in text and f"p_success {p} [{low}, {high}]" in text, (engine, text)
    assert "robust=default" in text and "pulley seats +-0.5 mm" in text
    pressure = winner.actuator.tension / (math.pi * 3.0**2)
    assert f"{pressure:.3f} MPa" in text and "6 mm bore" in text
    assert "actuator.tension 11.3522 (paper 10)" in text
    assert f"crouch {winner.robot.crouch_deg[1]:.2f} deg" in text
    # its wire travels further than the CDUJ6's 30 mm stroke: the sheet says what the stroke leaves of the jump
    limited, _ = simulate(specs_of(build_config(*WINNER, "actuator.stroke_limit=true")).nominal)
    assert f"MORE THAN THE STROKE: with the stroke limited (actuator.stroke_limit=true) the nominal jump is " \
           f"{limited.category}, height {limited.height:.1f} mm" in text


def test_a_robot_changed_in_one_number_is_not_measured(winner):
    records = load_measured()

    def composer(overrides: list[str]):
        return compose_config("build", overrides)

    assert measured_for(winner, records, composer, "default") is not None
    for change in ("robot.kp_flight=0.006", "robust.pulley_tol=1", "sim.dt=0.0005"):
        assert measured_for(build_config(*WINNER, change), records, composer, "default") is None, change
    assert measured_for(build_config(), records, composer, "default") is None  # Table 1's robot, cluster 1


def test_urdf_in_pybullet_jumps_exactly_as_the_project_pybullet_model(kit, winner):
    spec = specs_of(winner).pybullet
    text = (kit / "jumpwire.urdf").read_text()
    root = ET.fromstring(text)
    stops = {j.get("name"): j.find("limit") for j in root.iter("joint")}
    robot = spec.robot
    for i, name in enumerate(("hip", "knee", "ankle")):
        assert float(stops[name].get("lower")) == robot.stop_lower[i]
        assert float(stops[name].get("upper")) == robot.stop_upper[i]
    masses = {link.get("name"): float(link.find("inertial/mass").get("value")) for link in root.iter("link")
              if link.find("inertial") is not None}
    assert [masses[link.name] for link in robot.links] == [link.mass for link in robot.links]
    engine = PyBulletEngine(spec.physics, urdf=text)
    try:
        # the frames sit where the config's points are, the robot straight (q = 0 puts the trunk's CoM at 0)
        c = engine.client
        frames = {pb.getJointInfo(engine.body, j, physicsClientId=c)[12].decode(): j
                  for j in range(pb.getNumJoints(engine.body, physicsClientId=c))}
        engine.reset((0.0,) * 6)
        for k, (name, point) in enumerate(zip(("p0a", "p1a", "p2a", "p3a"),
                                              (spec.p0a, spec.p1a, spec.p2a, spec.p3a), strict=True)):
            x, _, z = pb.getLinkState(engine.body, frames[name], physicsClientId=c)[4]
            wx, wz = robot.world_point((0.0,) * 6, k, point)
            assert math.hypot(x - wx, z - wz) < 1e-8, name
        ours, _ = Jumper(spec, engine=engine).run_specs([spec])[0]
    finally:
        engine.close()
    project, _ = simulate(spec)
    assert project.differences(ours.as_row()) == {}
    assert project.lifted_off and project.height > 150


def test_mjcf_in_mujoco_jumps_exactly_as_the_project_mujoco_model(kit, winner, monkeypatch):
    spec = specs_of(winner).mujoco
    path = kit / "jumpwire.xml"
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "crouch"))
    assert list(data.qpos) == list(spec.robot.crouch_pose())
    assert data.ctrl[0] == -spec.tension and list(data.ctrl[1:]) == list(spec.robot.crouch)
    mujoco.mj_forward(model, data)  # the wire through the file's sites: as long as the model's wire
    wire = Wire(spec.robot, spec.p1a, spec.p2a)
    assert data.ten_length[0] == pytest.approx(wire.length(spec.robot.crouch), abs=1e-9)
    assert model.tendon_limited[0] == 0 and model.actuator_trntype[0] == mujoco.mjtTrn.mjTRN_TENDON

    text, built = path.read_text(), []

    def from_file(physics, capacity):  # the project's loop and rules, the engine compiled from the file
        built.append(MuJoCoWireEngine(physics, capacity, text))
        return built[-1]

    monkeypatch.setattr(jumper, "native_engine", from_file)
    ours, _ = simulate(spec)
    monkeypatch.undo()
    assert len(built) == 1 and built[0].xml == text
    project, _ = simulate(spec)
    assert project.differences(ours.as_row()) == {}
    assert project.success


def test_holes_that_overlap_are_one_line_before_any_work(tmp_path):
    with pytest.raises(UsageError) as err:
        check("build", [*WINNER, "kit.pulley_hole=60", f"hydra.run.dir={tmp_path}"], check_inputs)
    assert str(err.value).startswith("kit.pulley_hole=60: the shank's knee and P2a holes overlap")  # as typed
    with pytest.raises(UsageError) as err:
        check("build", ["design.x_h=2", "design.y_h=-124", f"hydra.run.dir={tmp_path}"], check_inputs)
    assert str(err.value).startswith("design=(2, -124, ") and "the thigh's hip and P1a holes overlap" in str(err.value)
    assert "\n" not in str(err.value) and not list(tmp_path.iterdir())


def test_the_paper_robot_kit_says_not_measured(tmp_path):
    cfg = build_config()
    write_kit(tmp_path, cfg, specs_of(cfg), None)
    text = " ".join(pypdf.PdfReader(tmp_path / "sheet.pdf").pages[0].extract_text().split())
    assert "not measured" in text and "none: Table 1's robot" in text


def test_a_pulley_beyond_the_links_lever_is_refused_and_the_scaled_robot_fits_a4(tmp_path):
    """P1a 85 mm above the hip: beyond the 30 mm a lever may reach off the thigh. The 1.5x robot's plates
    (its thigh 171 mm, the pulley's lever above the hip) still fit A4 at 1:1."""
    with pytest.raises(UsageError) as err:
        check("build", ["design.y_h=-40", f"hydra.run.dir={tmp_path}"], check_inputs)
    assert str(err.value).startswith("design.y_h=-40: puts P1a 85 mm above the hip, 85 mm off the thigh")
    scaled = build_config("robot=scaled", "actuator=strong")
    check_inputs(scaled)
    assert kit_problem(scaled, specs_of(scaled).nominal) is None


def test_help_says_what_it_writes_costs_and_an_example():
    text = help_text("build", about)
    assert text.startswith("python -m pipeline.build ") and "Cost: " in text and "sheet.pdf" in text
    assert "\n  python -m pipeline.build +optimized=best " in text and "--cfg job" in text
