"""Stage: which designs of a sweep get a Rerun recording, and writing them.

Every success (up to `replay.max_successes`, highest jumps first), the representative of each
reported cluster (the success nearest its cluster mean), and `replay.failures_per_kind` random designs
of each failure category are re-simulated with trajectory recording; each re-simulation must
reproduce the sweep's outcome row exactly (simulations are deterministic), which is checked here.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.config import ReplayConfig
from pipeline.model.design import PARAMETERS, design_of
from pipeline.model.robot import MM
from pipeline.outputs.figures.filmstrip import filmstrip_png
from pipeline.outputs.recordings.jump import write_jump_recording
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import DEGENERATE, ENGINE_CRASH, SUCCESS
from pipeline.sim.spec import RunSpec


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
        if category in (SUCCESS, DEGENERATE, ENGINE_CRASH):  # never simulated / would crash this process
            continue
        ids = group["design_id"].to_numpy()
        chosen = rng.choice(ids, min(cfg.failures_per_kind, len(ids)), replace=False)
        picks += [(int(i), str(category)) for i in sorted(chosen)]
    return pd.DataFrame(picks, columns=["design_id", "reason"])


def render(spec: RunSpec, rows: pd.DataFrame, picks: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, bytes]]:
    """Re-simulate the picked designs (`rows`: their outcome rows) and render their recordings and
    filmstrips; returns the table of replays and the files' bytes by relative path, so that the runner
    can cache them and a re-run only writes them out."""
    jumper = Jumper(spec)
    table = rows.set_index("design_id")
    entries, files = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        try:
            for pick in picks.itertuples(index=False):
                row = table.loc[pick.design_id]
                design = design_of(row)
                run = spec.with_design(design)
                outcome, traj = jumper.run_specs([run], record=True)[0]
                name = f"replay/{pick.reason}_design_{pick.design_id}.rrd"
                write_jump_recording(out / name, run, traj, outcome, design)
                film = ""
                if pick.reason.startswith("cluster_"):
                    film = f"filmstrip_{pick.reason}.png"
                    filmstrip_png(out / film, run.robot, run.wire(), traj, outcome,
                                  f"{pick.reason}: design {pick.design_id} {tuple(design.__dict__.values())} mm, "
                                  f"{outcome.category}, height {outcome.height:.0f} mm",
                                  threshold_mm=run.limits.height_threshold / MM)
                entries.append({"design_id": pick.design_id, "reason": pick.reason, "recording": name,
                                "filmstrip": film, "reproduced": not outcome.differences(row)})
        finally:
            jumper.close()
        for path in out.rglob("*"):
            if path.is_file():
                files[str(path.relative_to(out))] = path.read_bytes()
    return pd.DataFrame(entries, columns=["design_id", "reason", "recording", "filmstrip", "reproduced"]), files

