"""The build sheet: A4 pages drawn in millimetres at 1:1 (matplotlib), one PDF with a page per sheet and an
SVG per page. The first page holds the numbers a builder sets (stops, wire, tension and supply pressure,
tolerances, expected p_success, differences from Table 1), the second the robot in its crouch, each further
page one link plate with its holes dimensioned from the link's joint. Every page has a 50 mm check ruler."""

from __future__ import annotations

import logging
import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from pipeline.kit.plates import Plate
from pipeline.model.robot import Point

A4 = (210.0, 297.0)  # [mm]
INCH = 25.4  # [mm]
RULER = 50.0  # [mm] the check ruler's length
RULER_COLOR = (1.0, 0.0, 0.0)  # pure red: no other stroke on a page has it (tests find the ruler by it)
RULER_AT = (20.0, 18.0)  # [mm] its left end on the page
DRAWING = (15.0, 195.0, 42.0, 272.0)  # [mm] the area a plate is drawn in (x0, x1, y0, y1)
FONT = {"family": "DejaVu Sans"}
WRAP = 125  # characters per line of the first page


@dataclass(frozen=True)
class Crouch:
    """The robot standing in its crouch, foot flat, in mm (x forward, z up, the heel at x = 0): each link's
    boxes as polygons, the wire P0a..P3a, the joints with their angles [deg]."""

    boxes: tuple[tuple[Point, ...], ...]
    wire: tuple[Point, ...]
    joints: tuple[tuple[str, Point, float], ...]


@dataclass(frozen=True)
class Sheet:
    """What the sheet says: a title, the first page's sections (heading, lines), the crouch, the plates and
    the tolerance to write beside each hole (`tolerances`: hole kind -> +- mm)."""

    title: str
    sections: tuple[tuple[str, tuple[str, ...]], ...]
    crouch: Crouch
    plates: tuple[Plate, ...]
    tolerances: dict[str, float]


def fits(plate: Plate) -> bool:
    """Whether the plate fits the page's drawing area at 1:1."""
    x0, x1, y0, y1 = plate.bounds()
    return x1 - x0 <= DRAWING[1] - DRAWING[0] and y1 - y0 <= DRAWING[3] - DRAWING[2]


def write_sheet(sheet: Sheet, pdf: Path, svg_stem: Path) -> list[Path]:
    """The PDF (a page per sheet) and an SVG per page (`<svg_stem>_<n>.svg`); returns the files written."""
    written = [pdf]
    logging.getLogger("fontTools").setLevel(logging.WARNING)  # its font subsetting logs every table at INFO
    with matplotlib.rc_context({"pdf.fonttype": 42, "svg.fonttype": "none"}), PdfPages(pdf) as out:  # text as text
        for n, fig in enumerate(sheet_pages(sheet), 1):
            out.savefig(fig)
            path = svg_stem.with_name(f"{svg_stem.name}_{n}.svg")
            fig.savefig(path)
            written.append(path)
    return written


def sheet_pages(sheet: Sheet) -> list[Figure]:
    """The sheet's pages: the numbers, the crouch, then a plate per page."""
    return [_summary(sheet), _crouch_page(sheet), *(_plate_page(sheet, p) for p in sheet.plates)]


def _page(title: str) -> tuple[Figure, object]:
    """An A4 page whose data coordinates are millimetres on the paper, origin at the lower left."""
    fig = Figure(figsize=(A4[0] / INCH, A4[1] / INCH))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, A4[0])
    ax.set_ylim(0, A4[1])
    ax.set_axis_off()
    ax.text(15, 284, title, fontsize=12, weight="bold", **FONT)
    _ruler(ax)
    return fig, ax


def _ruler(ax: object) -> None:
    x0, y0 = RULER_AT
    ax.plot([x0, x0 + RULER], [y0, y0], color=RULER_COLOR, lw=0.6, solid_capstyle="butt")
    for mm in range(0, int(RULER) + 1, 5):
        tick = 3.0 if mm % 10 == 0 else 1.5
        ax.plot([x0 + mm, x0 + mm], [y0, y0 + tick], color=RULER_COLOR, lw=0.3, solid_capstyle="butt")
        if mm % 10 == 0:
            ax.text(x0 + mm, y0 + 4, f"{mm}", fontsize=5, ha="center", color=RULER_COLOR, **FONT)
    ax.text(x0 + RULER + 4, y0, f"check: {RULER:g} mm at 1:1 (print at 100 %, no fit to page)", fontsize=6,
            va="center", **FONT)


def _notes(ax: object, lines: list[str]) -> None:
    """A page's notes, above its ruler."""
    for k, line in enumerate(lines):
        ax.text(15, 36 - 3.5 * k, line, fontsize=6, **FONT)


def _dimension(ax: object, a: tuple[float, float], b: tuple[float, float], text: str) -> None:
    """A dimension line with arrows from a to b [page mm] and its value at the middle."""
    if abs(a[0] - b[0]) + abs(a[1] - b[1]) < 1e-9:
        return
    ax.annotate("", b, a, arrowprops={"arrowstyle": "<|-|>", "lw": 0.2, "color": "0.2", "shrinkA": 0,
                                      "shrinkB": 0, "mutation_scale": 3})
    vertical = abs(a[0] - b[0]) < 1e-9
    ax.text((a[0] + b[0]) / 2 - (1 if vertical else 0), (a[1] + b[1]) / 2 + (0 if vertical else 1), text,
            fontsize=4.5, ha="right" if vertical else "center", va="center" if vertical else "bottom",
            rotation=90 if vertical else 0, color="0.2", **FONT)


def _summary(sheet: Sheet) -> Figure:
    fig, ax = _page(sheet.title)
    y = 275.0
    for heading, lines in sheet.sections:
        ax.text(15, y, heading, fontsize=8, weight="bold", **FONT)
        y -= 4.2
        for line in (part for text in lines for part in textwrap.wrap(text, WRAP, subsequent_indent="    ")):
            ax.text(19, y, line, fontsize=6.5, **FONT)
            y -= 3.4
        y -= 2.0
    return fig


def _crouch_page(sheet: Sheet) -> Figure:
    """The crouch at 1:1 if it fits (else 1:2): the assembled robot laid on it shows its stops are right."""
    c = sheet.crouch
    xs = [p[0] for box in c.boxes for p in box] + [p[0] for p in c.wire]
    zs = [p[1] for box in c.boxes for p in box] + [p[1] for p in c.wire]
    width, height = DRAWING[1] - DRAWING[0], DRAWING[3] - DRAWING[2]
    scale = 1.0 if max(xs) - min(xs) <= width and max(zs) <= height else 0.5
    fig, ax = _page(f"{sheet.title}: the crouch, {'1:1' if scale == 1 else '1:2'}")
    ox = (DRAWING[0] + DRAWING[1]) / 2 - scale * (min(xs) + max(xs)) / 2
    oz = DRAWING[2]

    def at(p: Point) -> Point:
        return (ox + scale * p[0], oz + scale * p[1])

    ax.plot([DRAWING[0], DRAWING[1]], [oz, oz], color="black", lw=0.5)  # the ground
    for box in c.boxes:
        ax.add_patch(Polygon([at(p) for p in box], closed=True, fill=False, lw=0.4, color="black"))
    ax.plot(*zip(*(at(p) for p in c.wire), strict=True), color=(0.9, 0.45, 0.1), lw=0.5)
    for name, p in zip(("P0a", "P1a", "P2a", "P3a"), c.wire, strict=True):
        ax.text(*at((p[0] + 2, p[1] + 2)), name, fontsize=5, color=(0.9, 0.45, 0.1), **FONT)
    for name, p, angle in c.joints:
        ax.add_patch(Circle(at(p), 1.0, fill=False, lw=0.3, color="black"))
        ax.text(*at((p[0] + 3, p[1] - 4)), f"{name} {angle:.2f} deg", fontsize=5.5, **FONT)
    notes = ["the robot at rest in its crouch, the foot flat on the ground: each joint on its folding stop (page 1)",
             "the wire (orange) runs P0a-P1a-P2a-P3a; a joint's angle: its child link's turn from the straight leg",
             "(counter-clockwise, the robot's front to the right)"]
    _notes(ax, notes)
    return fig


def _plate_page(sheet: Sheet, plate: Plate) -> Figure:
    fig, ax = _page(f"{sheet.title}: {plate.link} plate, 1:1")
    x0, x1, y0, y1 = plate.bounds()
    # the plate's joint on the page: the plate centred in the drawing area
    ox = (DRAWING[0] + DRAWING[1]) / 2 - (x0 + x1) / 2
    oy = (DRAWING[2] + DRAWING[3]) / 2 - (y0 + y1) / 2
    ax.add_patch(Polygon([(x + ox, y + oy) for x, y in plate.outline], closed=True, fill=False, lw=0.4,
                         color="black"))
    ax.plot([ox + x0 - 5, ox + x1 + 5], [oy, oy], color="0.5", lw=0.2, ls=(0, (4, 2, 1, 2)))  # the joint's axes
    ax.plot([ox, ox], [oy + y0 - 5, oy + y1 + 5], color="0.5", lw=0.2, ls=(0, (4, 2, 1, 2)))
    right, label_y = min(ox + x1 + 8, 150.0), DRAWING[3] + 6
    for h in sorted(plate.holes, key=lambda h: -h.y):  # labels top to bottom, each beside its hole if it can be
        cx, cy = ox + h.x, oy + h.y
        ax.add_patch(Circle((cx, cy), h.diameter / 2, fill=False, lw=0.3, color="black"))
        ax.plot([cx - 1.5, cx + 1.5], [cy, cy], color="black", lw=0.15)
        ax.plot([cx, cx], [cy - 1.5, cy + 1.5], color="black", lw=0.15)
        tol = sheet.tolerances.get(h.kind)
        text = (f"{h.name} ({h.kind}): x {h.x:.2f}, y {h.y:.2f}" + (f" +-{tol:g}" if tol else "")
                + f" mm, hole {h.diameter:g}")
        label_y = min(cy, label_y - 6)
        ax.annotate(text, (cx, cy), (right, label_y), fontsize=5.5, va="center",
                    arrowprops={"arrowstyle": "-", "lw": 0.2, "color": "0.3"}, **FONT)
        if h.kind != "joint":  # ordinate dimensions from the joint's axes
            _dimension(ax, (ox, cy + 5), (cx, cy + 5), f"{h.x:.2f}")
            _dimension(ax, (cx - 5, oy), (cx - 5, cy), f"{h.y:.2f}")
    cx, cy = ox + plate.com[0], oy + plate.com[1]
    ax.add_patch(Circle((cx, cy), 1.2, fill=False, lw=0.3, color="0.3"))
    ax.text(cx + 2, cy - 3, "CoM", fontsize=4.5, color="0.3", **FONT)
    notes = [f"dimensions from the {plate.joint} axis (the dash-dot lines): x forward (the robot's front to the "
             f"right), y along the link towards the trunk; the straight leg (theta = 0)",
             f"mass {plate.mass:.1f} g with its centre of mass at x {plate.com[0]:.2f}, y {plate.com[1]:.2f} mm: "
             "the simulated robot's (Table 1 unless listed on page 1)",
             "tolerance: the pulley seats' and wire ends' the robot was checked at (page 1); joint holes are the axes"]
    _notes(ax, notes)
    return fig
