"""The design-space overview recording of a sweep (docs/recordings.md lists its entities)."""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

from pipeline.outputs.palette import CATEGORY_COLOR_NAMES, CATEGORY_COLORS, CLUSTER_COLOR_NAMES, CLUSTER_COLORS
from pipeline.outputs.recordings.stream import write_recording
from pipeline.sim.outcome import CATEGORIES, SUCCESS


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
    return write_recording(path, str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/overview/{digest}")),
                  f"jumpwire overview: {len(outcomes)} designs", overview_blueprint(), fill)
