"""The design-space overview recording of a sweep (docs/recordings.md lists its entities).

It opens on two flat views, the thigh pulley's plane (x_h, y_h) and the shank pulley's (x_k, y_k): every
success a large dot in its Ward cluster's colour over the swept grid's faint cells, the paper's Table 2
means gold with their names P1..P4 beside them, clear of the successes (or a line saying that no design
succeeded). Below, 3D views of (x_h, y_h, x_k), one y_k per step of the timeline `y_k_index` (or all of them),
opening at the y_k with the most successes (`slice_steps`): every design in its category's colour, successes
large, the rest small. The flat views draw y upwards (positions hold (x, -y)); hovering a dot names its design."""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

from pipeline.model.design import PARAMETERS
from pipeline.outputs.palette import (
    CATEGORY_COLOR_NAMES,
    CATEGORY_COLORS,
    PAPER_MEAN,
    RGB,
    cluster_color,
    cluster_color_name,
)
from pipeline.outputs.recordings.stream import write_recording
from pipeline.sim.outcome import CATEGORIES, SUCCESS

PLANES = (("thigh", "x_h", "y_h"), ("shank", "x_k", "y_k"))  # flat view, its horizontal and vertical axis
# [ui points]; the other categories are opaque (the viewer darkens a translucent point: orange read as brown)
# and large enough that their colours are told apart
SUCCESS_RADIUS, OTHER_RADIUS, PAPER_RADIUS = 5.0, 2.5, 7.0
LABEL_CLEARANCE = 0.07  # of the plane's span: a paper mean's label this far from every success marker
AXES = (("x_h", "red", (200, 0, 0)), ("y_h", "green", (0, 160, 0)), ("x_k", "blue", (0, 0, 200)))  # the 3D axes
GRID_CELL: RGB = (120, 120, 120)
PLANE_MARGIN = 0.08  # of the grid's span, around the swept box in the flat views


def _designs(n: int) -> str:
    return f"{n} design{'s' if n != 1 else ''}"


def _hex(color: RGB) -> str:
    return "#{:02x}{:02x}{:02x}".format(*color)


def overview_legend(counts: dict[str, int], clusters: dict[int, int], paper_means: Sequence[int]) -> str:
    """Colour -> meaning for the overview's points (the viewer draws no legend for spatial views)."""
    lines = [] if counts.get(SUCCESS) else [f"**No success**: {NO_SUCCESS}.", ""]
    lines += ["# Colours", "",
             "**Flat views** (thigh and shank pulley planes, y drawn upwards): the successes, large, over the "
             "swept grid's cells (small grey dots); **3D views**: every design at its (x_h, y_h, x_k), y_k on the "
             "timeline (scrub it; it opens at the y_k with the most successes), successes large, the rest small.", ""]
    if paper_means:
        lines += [f"- **gold, labelled P1..P{max(paper_means)}**: the paper's Table 2 means ({len(paper_means)}, "
                  "entity `paper/cluster_<i>` and `<plane>_plane/paper`)", ""]
    if clusters:
        lines += ["Successes by our Ward cluster (flat views; in 3D entity `clusters/cluster_<c>`, hidden: "
                  "show it in the blueprint panel):", ""]
    for c, n in clusters.items():
        lines.append(f"- **{cluster_color_name(c)}** {_hex(cluster_color(c))}: cluster {c}, {_designs(n)}")
    lines += ["", "Outcome categories (3D views, entity `designs/<category>`):", ""]
    for cat, n in counts.items():
        color = CATEGORY_COLORS.get(cat, (0, 0, 0))
        lines.append(f"- **{CATEGORY_COLOR_NAMES.get(cat, 'black')}** {_hex(color)}: `{cat}`, {_designs(n)}")
    lines += ["", "Toggle an entity in the blueprint panel (the panel button, top right)."]
    return "\n".join(lines)


def _scale(outcomes: pd.DataFrame, a: str, b: str) -> float:
    """[mm] the larger span of a flat view's two axes: its drawn size (one scale for both axes)."""
    return max(float(outcomes[a].max() - outcomes[a].min()), float(outcomes[b].max() - outcomes[b].min()), 1.0)


def _plane_bounds(outcomes: pd.DataFrame, a: str, b: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """The flat view's (x, y) range in its drawn coordinates (a, -b): the swept box with a margin."""
    (a_lo, a_hi), (b_lo, b_hi) = ((float(outcomes[p].min()), float(outcomes[p].max())) for p in (a, b))
    ma, mb = PLANE_MARGIN * max(a_hi - a_lo, 1.0), PLANE_MARGIN * max(b_hi - b_lo, 1.0)
    return (a_lo - ma, a_hi + ma), (-b_hi - mb, -b_lo + mb)


NO_SUCCESS = "no design of this grid succeeded: every category is in the 3D views below"


def opening_slice(index: np.ndarray, success: np.ndarray, m: int) -> int:
    """The y_k slice the overview opens at: the one holding the most successes, else the middle one."""
    return int(np.bincount(index[success], minlength=m).argmax()) if success.any() else (m - 1) // 2


def slice_steps(start: int, m: int) -> np.ndarray:
    """The y_k slice shown at each step of the timeline `y_k_index`: 0..m-1, then `start` once more unless it
    is the last one: the viewer opens at the last step (a loop selection only holds while the time moves)."""
    return np.arange(m) if start >= m - 1 else np.r_[np.arange(m), start]


def overview_eye(pos: np.ndarray) -> rrb.EyeControls3D:
    """An isometric eye (in units of each axis' span) on the box of (x_h, y_h, x_k) positions: the three axes
    60 degrees apart on screen (a view along one axis puts two on top of each other)."""
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    centre, span = (lo + hi) / 2, np.maximum(hi - lo, 1.0)
    return rrb.EyeControls3D(position=centre + span * np.array([-1.15, -1.15, 1.15]), look_target=centre,
                             eye_up=(0.0, 0.0, 1.0))


def overview_blueprint(outcomes: pd.DataFrame, any_success: bool) -> rrb.Blueprint:
    contents = ["designs/**", "clusters/**", "paper/**", "axes/**"]
    hidden = {"clusters": rrb.EntityBehavior(visible=False)}  # the successes' cluster colours live in the flat views
    everything = rrb.VisibleTimeRange("y_k_index", start=rrb.TimeRangeBoundary.infinite(),
                                      end=rrb.TimeRangeBoundary.infinite())
    none = "" if any_success else " (no success)"
    axes = ", ".join(f"{a} ({colour})" for a, colour, _ in AXES)
    eye = overview_eye(outcomes[["x_h", "y_h", "x_k"]].to_numpy(dtype=float))
    planes = []
    for plane, a, b in PLANES:
        x_range, y_range = _plane_bounds(outcomes, a, b)
        (a_lo, a_hi), (b_lo, b_hi) = ((outcomes[p].min(), outcomes[p].max()) for p in (a, b))
        planes.append(rrb.Spatial2DView(origin=f"{plane}_plane",
                                        name=f"{plane} pulley [mm]: {a} {a_lo:g}..{a_hi:g} (right), "
                                             f"{b} {b_lo:g}..{b_hi:g} (up){none}",
                                        visual_bounds=rrb.VisualBounds2D(x_range=x_range, y_range=y_range)))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Horizontal(*planes),
                rrb.Tabs(rrb.Spatial3DView(origin="/", contents=contents, overrides=hidden, eye_controls=eye,
                                           name=f"every design at the selected y_k{none}: {axes} [mm]"),
                         rrb.Spatial3DView(origin="/", contents=contents, overrides=hidden, eye_controls=eye,
                                           name=f"all y_k{none}: {axes} [mm]", time_ranges=[everything])),
                row_shares=[3, 2],
            ),
            rrb.Vertical(rrb.TextDocumentView(origin="info/legend", name="colours"),
                         rrb.TextDocumentView(origin="info/y_k", name="y_k slice"), row_shares=[4, 1]),
            column_shares=[3, 1],
        ),
        rrb.TimePanel(state="collapsed", timeline="y_k_index"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


def label_positions(means: np.ndarray, markers: np.ndarray, scale: float) -> np.ndarray:
    """Where to write each paper mean's name in a flat view (drawn coordinates): beside its mean, in the
    direction (of eight) farthest from every success marker, the other means and the labels placed before."""
    angles = np.arange(8) * np.pi / 4
    offsets = LABEL_CLEARANCE * 1.2 * scale * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    placed: list[np.ndarray] = []
    for i, mean in enumerate(means):
        candidates = mean + offsets
        others = np.concatenate([markers.reshape(-1, 2), np.delete(means, i, axis=0), np.array(placed).reshape(-1, 2)])
        if len(others) == 0:
            placed.append(candidates[2])  # above
            continue
        gap = np.linalg.norm(candidates[:, None, :] - others[None, :, :], axis=2).min(axis=1)
        placed.append(candidates[int(np.argmax(gap))])
    return np.array(placed).reshape(-1, 2)


def _hover(rows: pd.DataFrame) -> list[str]:
    ids = rows["design_id"] if "design_id" in rows.columns else rows.index
    height = rows["height"] if "height" in rows.columns else pd.Series(np.nan, index=rows.index)
    return [f"design {i}: ({xh:g}, {yh:g}, {xk:g}, {yk:g}) mm, height {h:.0f} mm"
            for i, xh, yh, xk, yk, h in zip(ids, rows["x_h"], rows["y_h"], rows["x_k"], rows["y_k"], height,
                                          strict=True)]


def _log_planes(rec: rr.RecordingStream, outcomes: pd.DataFrame, groups: dict[str, tuple[np.ndarray, RGB]],
                paper_means: dict[int, tuple[float, float, float, float]]) -> None:
    """Each flat view: the grid's cells, the swept box, the successes by group (entity name -> mask of
    `outcomes`, colour) and the paper's means."""
    for plane, a, b in PLANES:
        root = f"{plane}_plane"
        cells = outcomes[[a, b]].drop_duplicates().to_numpy(dtype=float)
        rec.log(f"{root}/grid", rr.Points2D(cells * [1, -1], radii=rr.Radius.ui_points([1.0]), colors=[GRID_CELL],
                                            draw_order=1.0), static=True)
        lo, hi = cells.min(axis=0), cells.max(axis=0)
        rec.log(f"{root}/box", rr.LineStrips2D([[(lo[0], -lo[1]), (hi[0], -lo[1]), (hi[0], -hi[1]), (lo[0], -hi[1]),
                                                 (lo[0], -lo[1])]], colors=[GRID_CELL], draw_order=0.5,
                                               labels=["the swept grid"], show_labels=False), static=True)
        for name, (mask, color) in groups.items():
            rows = outcomes[mask]
            rec.log(f"{root}/{name}", rr.Points2D(rows[[a, b]].to_numpy(dtype=float) * [1, -1], colors=[color],
                                                  radii=rr.Radius.ui_points([SUCCESS_RADIUS]), labels=_hover(rows),
                                                  show_labels=False, draw_order=10.0), static=True)
        if paper_means:
            ia, ib = PARAMETERS.index(a), PARAMETERS.index(b)
            means = sorted(paper_means.items())
            at = np.array([(m[ia], -m[ib]) for _, m in means], dtype=float)
            names = [f"P{k}" for k, _ in means]
            rec.log(f"{root}/paper", rr.Points2D(at, colors=[PAPER_MEAN], radii=rr.Radius.ui_points([PAPER_RADIUS]),
                                                 show_labels=False, labels=names, draw_order=20.0), static=True)
            success = np.any([mask for mask, _ in groups.values()], axis=0) if groups else np.zeros(len(outcomes), bool)
            markers = outcomes.loc[success, [a, b]].to_numpy(dtype=float) * [1, -1]
            rec.log(f"{root}/paper_labels", rr.Points2D(label_positions(at, markers, _scale(outcomes, a, b)),
                                                        radii=[0.0], colors=[PAPER_MEAN], labels=names,
                                                        show_labels=True, draw_order=30.0), static=True)
        if not groups:
            # low in the box (the view's y runs down the screen), where few means lie
            low = ((lo[0] + hi[0]) / 2, -lo[1] - 0.12 * (hi[1] - lo[1]))
            rec.log(f"{root}/no_success", rr.Points2D([low], radii=[0.0], colors=[(60, 60, 60)],
                                                      labels=[NO_SUCCESS], show_labels=True, draw_order=30.0),
                    static=True)


def write_overview_recording(path: Path, outcomes: pd.DataFrame,
                             paper_means: dict[int, tuple[float, float, float, float]],
                             labels: pd.Series | None) -> Path:
    """Write the sweep's design-space overview (entities: module docstring) atomically to `path`.

    `outcomes`: one row per design with x_h, y_h, x_k, y_k [mm] and `category`, optionally `design_id`,
    `height` (hover text) and `cluster` (int, -1 for non-successes). `labels`: cluster labels, used instead
    of the `cluster` column when given; matched on the `outcomes` column named like their index (e.g.
    `design_id`), else on `outcomes.index`; designs without a label (missing, -1 or NaN) belong to no
    cluster. `paper_means`: Table 2's cluster number -> (x_h, y_h, x_k, y_k) [mm]."""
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
    clustered = np.zeros(len(outcomes), dtype=bool) if cluster is None else success & (cluster >= 0)
    cluster_sizes = {} if cluster is None else {
        c: int((success & (cluster == c)).sum()) for c in sorted(set(cluster[clustered].tolist()))}
    groups = {f"cluster_{c}": (success & (cluster == c), cluster_color(c)) for c in cluster_sizes}
    if (success & ~clustered).any():
        groups[SUCCESS] = (success & ~clustered, CATEGORY_COLORS[SUCCESS])

    start = opening_slice(index, success, m)
    steps = slice_steps(start, m)

    def fill(rec: rr.RecordingStream) -> None:
        seq = [rr.TimeColumn("y_k_index", sequence=np.arange(len(steps)))]
        rec.log("info/legend", rr.TextDocument(overview_legend({c: int((category == c).sum()) for c in ordered},
                                                               cluster_sizes, sorted(paper_means)),
                                               media_type=rr.MediaType.MARKDOWN), static=True)
        _log_planes(rec, outcomes, groups, paper_means)

        def points(entity: str, mask: np.ndarray, color: tuple[int, ...], ui_radius: float) -> None:
            rec.log(entity, rr.Points3D.from_fields(colors=[color], radii=rr.Radius.ui_points([ui_radius])),
                    static=True)
            shown = [pos[mask & (index == i)] for i in steps]
            rec.send_columns(entity, indexes=seq, columns=rr.Points3D.columns(
                positions=np.concatenate(shown).reshape(-1, 3)).partition([len(p) for p in shown]))

        for cat in ordered:
            color = CATEGORY_COLORS.get(cat, (0, 0, 0))
            if cat == SUCCESS:
                points(f"designs/{cat}", category == cat, color, SUCCESS_RADIUS)
            else:
                points(f"designs/{cat}", category == cat, color, OTHER_RADIUS)
        for c in cluster_sizes:
            points(f"clusters/cluster_{c}", success & (cluster == c), cluster_color(c), SUCCESS_RADIUS)
        for i, mean in sorted(paper_means.items()):
            x_h, y_h, x_k, y_k = (float(v) for v in mean)
            marker = rr.Points3D([(x_h, y_h, x_k)], radii=rr.Radius.ui_points([PAPER_RADIUS]), colors=[PAPER_MEAN],
                                 labels=[f"P{i}"], show_labels=False)  # named on hover: a label covers successes
            rec.log(f"paper/cluster_{i}", marker, static=True)
        if m:
            lo = pos.min(axis=0)
            span = np.maximum(pos.max(axis=0) - lo, 1.0)
            rec.log("axes", rr.Arrows3D(origins=[lo] * 3, vectors=np.diag(span), colors=[c for _, _, c in AXES],
                                        labels=[f"{a} [mm]" for a, _, _ in AXES], show_labels=False), static=True)
            texts = []
            for step, i in enumerate(steps):
                here = category[index == i]
                counts = ", ".join(f"{c} {int((here == c).sum())}" for c in ordered if (here == c).any())
                why = "the slice with the most successes" if success.any() else "the middle slice (no success)"
                again = f", shown again here at the end of the timeline: {why}" if step == m else ""
                texts.append(f"**y_k = {y_values[i]:g} mm** (index {i} of {m - 1}{again}): {len(here)} designs; "
                             f"{counts}")
            rec.send_columns("info/y_k", indexes=seq, columns=rr.TextDocument.columns(
                text=texts, media_type=[rr.MediaType.MARKDOWN] * len(steps)))

    digest = hashlib.sha256(pd.util.hash_pandas_object(outcomes[["x_h", "y_h", "x_k", "y_k", "category"]],
                                                       index=False).to_numpy().tobytes()).hexdigest()
    blueprint = overview_blueprint(outcomes, bool(success.any()))
    return write_recording(path, str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/overview/{digest}")),
                           f"jumpwire overview: {len(outcomes)} designs", blueprint, fill)
