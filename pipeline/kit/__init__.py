"""A robot's build kit (`python -m pipeline.build`): the build sheet (PDF and SVG), a DXF per link plate, and
the robot as URDF and MJCF, all from the run specs the entry point built from the validated config."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.config import BuildConfig
from pipeline.kit.models import mjcf_text, urdf_text
from pipeline.kit.plates import Plate, overlaps, plates, write_dxf
from pipeline.kit.sheet import Crouch, Sheet, fits, write_sheet
from pipeline.model import paper
from pipeline.model.robot import MM
from pipeline.sim.jumper import simulate
from pipeline.sim.outcome import Outcome
from pipeline.sim.spec import RunSpec


@dataclass(frozen=True)
class Reliability:
    """p_success measured for this robot: per engine (successes, runs, Wilson low, high), and where from."""

    source: str
    engines: dict[str, tuple[int, int, float, float]]
    group: str  # the tolerance (robust) group it was measured under


@dataclass(frozen=True)
class Specs:
    """The runs the kit is built from: the nominal jump's (the config's engine), MuJoCo's (the MJCF) and
    pybullet's (the URDF), each with its engine's own settings at the config's timestep."""

    nominal: RunSpec
    mujoco: RunSpec
    pybullet: RunSpec


def kit_plates(cfg: BuildConfig, spec: RunSpec) -> list[Plate]:
    return plates(spec.robot, spec.p1a, spec.p2a, cfg.kit)


def kit_problem(cfg: BuildConfig, spec: RunSpec) -> str | None:
    """Why the kit cannot be drawn (holes that overlap, a plate larger than the page), or None."""
    for plate in kit_plates(cfg, spec):
        problem = overlaps(plate)
        if problem is None and not fits(plate):
            x0, x1, y0, y1 = plate.bounds()
            problem = f"the {plate.link} plate ({x1 - x0:.0f} x {y1 - y0:.0f} mm) does not fit an A4 page at 1:1"
        if problem is not None:
            return problem
    return None


def write_kit(out: Path, cfg: BuildConfig, specs: Specs, measured: Reliability | None) -> list[Path]:
    """Every file of the kit into `out`; returns them in the order written."""
    parts = out / "parts"
    parts.mkdir(parents=True, exist_ok=True)
    written = []
    for plate in kit_plates(cfg, specs.nominal):
        path = parts / f"{plate.link}.dxf"
        write_dxf(plate, path)
        written.append(path)
    for name, text in (("jumpwire.urdf", urdf_text(specs.pybullet)), ("jumpwire.xml", mjcf_text(specs.mujoco))):
        (out / name).write_text(text)
        written.append(out / name)
    written += write_sheet(build_sheet(cfg, specs, measured), out / "sheet.pdf", out / "sheet")
    return written


def build_sheet(cfg: BuildConfig, specs: Specs, measured: Reliability | None) -> Sheet:
    """What the sheet says, its nominal jump simulated."""
    outcome, _ = simulate(specs.nominal)
    act = cfg.actuator
    limited = None  # beyond a stroke the model ignores, the same jump with the stroke limited
    if not act.stroke_limit and outcome.wire_travel > act.stroke:
        limited, _ = simulate(dataclasses.replace(specs.nominal, stroke=act.stroke * MM))
    tolerances = {"pulley": cfg.robust.pulley_tol, "wire end": cfg.robust.wire_end_tol}
    return Sheet(f"Build sheet: robot {cfg.robot.name}", _sections(cfg, specs.nominal, outcome, limited, measured),
                 crouch(specs.nominal), tuple(kit_plates(cfg, specs.nominal)), tolerances)


def crouch(spec: RunSpec) -> Crouch:
    """The robot in its crouch pose (`Robot.crouch_pose`), in mm."""
    robot = spec.robot
    place = robot.place(np.array([robot.crouch_pose()]))

    def mm(z: complex) -> tuple[float, float]:
        return (z.real / MM, z.imag / MM)

    corners, link_of = robot.corners(place)
    boxes = tuple(tuple(mm(z) for z in corners[0, i:i + 4]) for i in range(0, len(link_of), 4))
    joints = tuple((name, mm(robot.points(place, k + 1, robot.joints[k])[0, 0]), math.degrees(robot.crouch[k]))
                   for k, name in enumerate(("hip", "knee", "ankle")))
    return Crouch(boxes, tuple(mm(z) for z in spec.wire().world_points(place)[0]), joints)


def _sections(cfg: BuildConfig, spec: RunSpec, outcome: Outcome, limited: Outcome | None,
              measured: Reliability | None) -> tuple[tuple[str, tuple[str, ...]], ...]:
    robot, act, rc = spec.robot, cfg.actuator, cfg.robust
    wire = spec.wire()
    crouch_length = wire.length(robot.crouch) / MM
    straight = wire.length((0.0, 0.0, 0.0)) / MM
    deg = [math.degrees(a) for a in robot.crouch]
    stops = []
    for i, name in enumerate(("hip", "knee", "ankle")):
        lo, hi = math.degrees(robot.stop_lower[i]), math.degrees(robot.stop_upper[i])
        on = {hi: lo, lo: hi}.get(deg[i])
        stops.append(f"{name}: crouch {deg[i]:.2f} deg, " + (f"its folding stop; the other stop at {on:.2f} deg"
                     if on is not None else f"within its stops {lo:.2f} and {hi:.2f} deg"))
    d = cfg.design
    wire_lines = (f"P0a-P1a-P2a-P3a through point pulleys: {crouch_length:.2f} mm at the crouch, "
                  f"{straight:.2f} mm with the leg straight",
                  f"travel from the crouch to lift-off: {outcome.wire_travel:.2f} mm in the nominal jump (the actuator "
                  f"strokes {act.stroke:g} mm, {'limited' if act.stroke_limit else 'not limited'} in the model)",
                  *(() if limited is None else (
                      f"MORE THAN THE STROKE: with the stroke limited (actuator.stroke_limit=true) the nominal jump is "
                      f"{limited.category}, height {limited.height:.1f} mm: a longer stroke or another design",)),
                  f"pulleys (design, Sigma0): x_h {d.x_h:.2f}, y_h {d.y_h:.2f}, x_k {d.x_k:.2f}, y_k {d.y_k:.2f} mm")
    tension = [f"T = {spec.tension:.2f} N, held to +-{rc.tension_rel:.0%} in the checks"]
    if act.bore is None:
        tension.append("supply pressure: no cylinder bore given (actuator.bore)")
    else:
        area = math.pi * act.bore**2 / 4
        p = spec.tension / area
        limit = "" if act.max_pressure is None else (
            f", {'ABOVE' if p > act.max_pressure else 'within'} its {act.max_pressure:g} MPa maximum")
        tension.append(f"supply pressure T / area = {p:.3f} MPa ({p * (1 - rc.tension_rel):.3f}-"
                       f"{p * (1 + rc.tension_rel):.3f}) for the {act.bore:g} mm bore ({area:.1f} mm2){limit}")
    tol = (f"pulley seats +-{rc.pulley_tol:g} mm and wire ends +-{rc.wire_end_tol:g} mm per coordinate, tension "
           f"+-{rc.tension_rel:.0%}, ground friction {rc.friction[0]:g}-{rc.friction[1]:g}, timestep "
           f"{spec.dt * 1e3:g} ms / {', '.join(str(f) for f in rc.dt_factors)}")
    if measured is None:
        expected = ("not measured: no record of conf/measured.yaml is this robot, design and tolerance group",
                    f"tolerances to check it at: {tol}")
    else:
        expected = tuple(f"{e}: {k} of {n} runs, p_success {k / n:.2f} [{lo:.2f}, {hi:.2f}] "
                         f"(95 % Wilson)" for e, (k, n, lo, hi) in measured.engines.items())
        expected += (f"under the tolerance group robust={measured.group}: {tol}", f"source: {measured.source}")
    nominal = (f"{spec.physics.engine}, dt {spec.dt * 1e3:g} ms: "
               f"{outcome.category}, height {outcome.height:.1f} mm (threshold {cfg.outcome.height_threshold:g} mm)",)
    differs = tuple(paper.differences(cfg.robot, cfg.actuator.tension)) or ("none: Table 1's robot",)
    return (("Joint stops (the crouch is the folding stop: the wire pulls each joint onto it)", tuple(stops)),
            ("Wire", wire_lines), ("Tension and actuator supply", tuple(tension)),
            ("Expected p_success", expected), ("Nominal jump", nominal),
            ("Differences from Table 1 (key: ours (paper's))", differs),
            ("Files", ("parts/<link>.dxf: plates to cut, mm, layers CUT, HOLES (cut) and LABELS (not cut)",
                       "jumpwire.urdf, jumpwire.xml (MJCF): the simulated robot, pulleys and wire ends as frames/sites",
                       "docs/build.md: how to cut, assemble and open the models")))
