"""Which designs of a sweep get a Rerun recording, and writing them (issue: visual replay).

Every success (up to `replay.max_successes`, highest jumps first), the representative of each
reported cluster (the success nearest its cluster mean), and `replay.failures_per_kind` random designs
of each failure category are re-simulated with trajectory recording; each re-simulation must
reproduce the sweep's outcome row exactly (simulations are deterministic), which is checked here.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.config import DesignConfig, JumpConfig, ReplayConfig
from pipeline.filmstrip import filmstrip_png
from pipeline.jump import Jumper, design_points, settings_line
from pipeline.outcome import DEGENERATE, SUCCESS, Outcome
from pipeline.replay import write_jump_recording
from pipeline.stages.grid import PARAMETERS
from pipeline.tendon import Wire


def select(outcomes: pd.DataFrame, labels: pd.DataFrame, stats: pd.DataFrame, cfg: ReplayConfig) -> pd.DataFrame:
    """design_id and why it is replayed (`success`, `cluster_<k>`, or the failure category)."""
    picks: list[tuple[int, str]] = []
    ok = outcomes[outcomes["category"] == SUCCESS].sort_values("height", ascending=False)
    picks += [(int(i), SUCCESS) for i in ok["design_id"].head(cfg.max_successes)]
    members = ok.merge(labels, on="design_id")
    for row in stats.itertuples(index=False):
        group = members[members["cluster"] == row.cluster]
        mean = np.array([getattr(row, f"{p}_mean") for p in PARAMETERS])
        nearest = np.linalg.norm(group[list(PARAMETERS)].to_numpy() - mean, axis=1).argmin()
        picks.append((int(group["design_id"].iloc[nearest]), f"cluster_{row.cluster}"))
    rng = np.random.default_rng(cfg.seed)
    for category, group in outcomes.groupby("category", sort=True):
        if category in (SUCCESS, DEGENERATE):
            continue
        ids = group["design_id"].to_numpy()
        chosen = rng.choice(ids, min(cfg.failures_per_kind, len(ids)), replace=False)
        picks += [(int(i), str(category)) for i in sorted(chosen)]
    return pd.DataFrame(picks, columns=["design_id", "reason"])


def _same(a: dict, b: dict) -> bool:
    return all(a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k])) for k in a)


def write(out: Path, cfg: JumpConfig, outcomes: pd.DataFrame, picks: pd.DataFrame, log=print) -> pd.DataFrame:
    """Write replay/<reason>_design_<id>.rrd (and a filmstrip PNG per cluster representative)."""
    jumper = Jumper(cfg)
    settings, threshold = settings_line(cfg), cfg.outcome.height_threshold
    table = outcomes.set_index("design_id")
    rows = []
    try:
        for pick in picks.itertuples(index=False):
            row = table.loc[pick.design_id]
            design = DesignConfig(*(float(row[p]) for p in PARAMETERS))
            outcome, traj = jumper.run(design, record=True)
            expected = {k: row[k].item() if hasattr(row[k], "item") else row[k] for k in Outcome.columns()}
            matches = _same(outcome.as_row(), expected)
            if not matches:
                log(f"[replay] WARNING: design {pick.design_id} did not reproduce its sweep outcome")
            wire = Wire(jumper.robot, *design_points(design))
            path = write_jump_recording(out / "replay" / f"{pick.reason}_design_{pick.design_id}.rrd", jumper.robot,
                                        wire, traj, outcome, design, settings, threshold)
            film = None
            if pick.reason.startswith("cluster_"):
                film = filmstrip_png(out / f"filmstrip_{pick.reason}.png", jumper.robot, wire, traj,
                                     f"{pick.reason}: design {pick.design_id} {tuple(design.__dict__.values())} mm, "
                                     f"{outcome.category}, height {outcome.height:.0f} mm")
            rows.append({"design_id": pick.design_id, "reason": pick.reason, "recording": str(path.relative_to(out)),
                         "filmstrip": str(film.relative_to(out)) if film else "", "reproduced": matches})
    finally:
        jumper.close()
    return pd.DataFrame(rows, columns=["design_id", "reason", "recording", "filmstrip", "reproduced"])
