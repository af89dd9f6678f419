"""The robust stage's design-space recording: every design of the ensemble at (x_h, y_h, x_k), one y_k
per step of the timeline, coloured by p_success."""

from __future__ import annotations

import hashlib
import uuid
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb
from matplotlib import colormaps

from pipeline.outputs.recordings.stream import write_recording


def _colour(p: np.ndarray) -> np.ndarray:
    rgba = colormaps["magma"](np.clip(p, 0, 1))
    return (rgba[:, :3] * 255).astype(np.uint8)


def write_robust_overview(path: Path, table: pd.DataFrame, paper_means: dict) -> Path:
    """Rerun overview of the ensemble's designs at (x_h, y_h, x_k), one y_k per time step, coloured by
    p_success (magma: black 0 ... yellow 1); robust ones larger."""
    y_values = np.sort(table["y_k"].unique()) if len(table) else np.array([])
    index = np.searchsorted(y_values, table["y_k"].to_numpy())
    pos = table[["x_h", "y_h", "x_k"]].to_numpy(dtype=float)
    colours = _colour(table["p_success"].to_numpy(dtype=float))
    radius = np.where(table["p_low"].to_numpy(dtype=float) > 0, 5.0, 2.5)
    means = "; ".join(f"P{k} {mean[3]:g}" for k, mean in sorted(paper_means.items()))
    legend = f"\n\nP1-P4: the paper's cluster means at their (x_h, y_h, x_k); their y_k [mm]: {means}" if means else ""

    def fill(rec: rr.RecordingStream) -> None:
        for i, y in enumerate(y_values):
            rec.set_time("y_k_index", sequence=i)
            here = index == i
            rec.log("designs/p_success", rr.Points3D(pos[here], colors=colours[here],
                                                     radii=rr.Radius.ui_points(radius[here].tolist()),
                                                     labels=[f"p {p:.2f}" for p in table["p_success"][here]]))
            rec.log("info/y_k", rr.TextDocument(f"**y_k = {y:g} mm**: {int(here.sum())} designs in the ensemble; "
                                                f"best p_success {table['p_success'][here].max():.2f}" + legend,
                                                media_type=rr.MediaType.MARKDOWN))
        for k, mean in sorted(paper_means.items()):
            rec.log(f"paper/cluster_{k}", rr.Points3D([tuple(float(v) for v in mean[:3])],
                                                     radii=rr.Radius.ui_points([8.0]), colors=[(0, 160, 255)],
                                                     labels=[f"P{k}"],
                                                     show_labels=True), static=True)

    blueprint = rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(origin="/", contents=["designs/**", "paper/**"], name="p_success at the selected y_k"),
        rrb.TextDocumentView(origin="info", name="y_k slice"), column_shares=[3, 1]))
    digest = hashlib.sha256(pd.util.hash_pandas_object(table[["design_id", "p_success"]], index=False)
                            .to_numpy().tobytes()).hexdigest() if len(table) else "empty"
    return write_recording(path, str(uuid.uuid5(uuid.NAMESPACE_URL, f"jumpwire/robust_overview/{digest}")),
                  f"jumpwire robust overview: {len(table)} designs", blueprint, fill)
