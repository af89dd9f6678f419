"""The link plates a laser cutter cuts: each link's side profile at theta = 0 in millimetres, in its frame
from its joint (x forward across the leg, y along it, towards the trunk +), with a hole at each joint,
pulley seat and wire end; one DXF per plate (ezdxf), read back by tests/test_build.py."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import ezdxf
from ezdxf import units

from pipeline.config import KitConfig
from pipeline.model.robot import LINKS, MM, Point, Robot, box_corners

CUT, HOLES, LABELS = "CUT", "HOLES", "LABELS"  # DXF layers: the outline and the holes are cut, labels are not
JOINT_NAMES = ("hip", "knee", "ankle")


@dataclass(frozen=True)
class Hole:
    name: str  # "hip", "P1a", ...
    kind: str  # "joint", "pulley" or "wire end"
    x: float  # [mm] from the plate's joint
    y: float
    diameter: float  # [mm]


@dataclass(frozen=True)
class Plate:
    """One link's plate: its outline (a convex polygon) and holes, in mm from `joint`, its reference."""

    link: str
    joint: str  # the joint its dimensions are given from (the trunk's: the hip, its only joint)
    outline: tuple[Point, ...]
    holes: tuple[Hole, ...]
    mass: float  # [g] the link's mass in the model (the trunk's with the actuator)
    com: Point  # [mm] its centre of mass, from `joint`

    def bounds(self) -> tuple[float, float, float, float]:
        xs, ys = [p[0] for p in self.outline], [p[1] for p in self.outline]
        return min(xs), max(xs), min(ys), max(ys)


def wire_points(robot: Robot, p1a: Point, p2a: Point) -> tuple[Point, Point, Point, Point]:
    """P0a..P3a [m], Sigma0 at theta = 0, with the design's pulleys."""
    return robot.p0a, p1a, p2a, robot.p3a


def plates(robot: Robot, p1a: Point, p2a: Point, kit: KitConfig) -> list[Plate]:
    """The four plates of the robot (trunk with the actuator, thigh, shank, foot) for a design's pulleys."""
    hip, knee, ankle = robot.joints
    refs = (hip, hip, knee, ankle)
    points = wire_points(robot, p1a, p2a)
    kinds = ("wire end", "pulley", "pulley", "wire end")
    sizes = {"joint": kit.joint_hole, "pulley": kit.pulley_hole, "wire end": kit.wire_end_hole}
    out = []
    for k, link in enumerate(robot.links):
        ref = refs[k]

        def local(p: Point, ref: Point = ref) -> Point:
            return ((p[0] - ref[0]) / MM, (p[1] - ref[1]) / MM)

        joints = [JOINT_NAMES[j] for j in (k - 1, k) if 0 <= j < 3]
        holes = [Hole(name, "joint", *local(robot.joints[JOINT_NAMES.index(name)]), sizes["joint"]) for name in joints]
        holes.append(Hole(f"P{k}a", kinds[k], *local(points[k]), sizes[kinds[k]]))
        corners = [local(c) for box in link.boxes for c in box_corners(*box)]
        for h in holes:  # a hole beyond the box keeps `edge` of plate around it
            r = h.diameter / 2 + kit.edge
            corners += [(h.x + dx, h.y + dy) for dx in (-r, r) for dy in (-r, r)]
        out.append(Plate(LINKS[k], JOINT_NAMES[max(k - 1, 0)], tuple(convex_hull(corners)), tuple(holes),
                         link.mass * 1e3, local(link.com)))
    return out


def convex_hull(points: list[Point]) -> list[Point]:
    """The convex hull, counter-clockwise, of a set of points (Andrew's monotone chain)."""
    pts = sorted(set(points))

    def cross(o: Point, a: Point, b: Point) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq: list[Point]) -> list[Point]:
        chain: list[Point] = []
        for p in seq:
            while len(chain) >= 2 and cross(chain[-2], chain[-1], p) <= 0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return lower[:-1] + upper[:-1]


def overlaps(plate: Plate) -> str | None:
    """Why two holes of a plate cannot both be cut (they overlap or touch), or None."""
    for i, a in enumerate(plate.holes):
        for b in plate.holes[i + 1:]:
            gap = ((a.x - b.x) ** 2 + (a.y - b.y) ** 2) ** 0.5 - (a.diameter + b.diameter) / 2
            if gap <= 0:
                return (f"the {plate.link}'s {a.name} and {b.name} holes overlap ({a.diameter:g} and {b.diameter:g} mm "
                        f"holes {gap + (a.diameter + b.diameter) / 2:.2f} mm apart)")
    return None


def write_dxf(plate: Plate, path: Path) -> None:
    """The plate as a DXF in millimetres: the outline and the holes on layers to cut, names on a layer not cut."""
    logging.getLogger("ezdxf").setLevel(logging.WARNING)  # it logs each header variable it leaves out at INFO
    doc = ezdxf.new("R2010", setup=True)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1  # metric
    for name, color in ((CUT, 7), (HOLES, 1), (LABELS, 3)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    msp.add_lwpolyline(plate.outline, close=True, dxfattribs={"layer": CUT})
    for h in plate.holes:
        msp.add_circle((h.x, h.y), h.diameter / 2, dxfattribs={"layer": HOLES})
        msp.add_text(h.name, height=2.0, dxfattribs={"layer": LABELS}).set_placement((h.x + h.diameter, h.y + 1.0))
    doc.saveas(path)
