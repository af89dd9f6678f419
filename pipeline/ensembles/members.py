"""Recording ensemble members of one design side by side (`pipeline.outputs.recordings.members`): which
members, and what each shows of how its run differs from the nominal one."""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pipeline.config import RobustConfig
from pipeline.ensembles.factors import draws, member, shown
from pipeline.model.design import design_of
from pipeline.outputs.recordings.members import Member, members_table, write_members_recording
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.rules import landing_margin
from pipeline.sim.spec import RunSpec


def pick_members(categories: Sequence[str], n: int) -> list[int]:
    """Up to n member indices showing every outcome present: round-robin over the outcome kinds (success
    first, then in order of first appearance), each kind's members in Sobol order."""
    kinds = sorted(dict.fromkeys(categories), key=lambda c: c != SUCCESS)
    queues = {k: [i for i, c in enumerate(categories) if c == k] for k in kinds}
    picked: list[int] = []
    while len(picked) < n and any(queues.values()):
        for k in kinds:
            if queues[k] and len(picked) < n:
                picked.append(queues[k].pop(0))
    return sorted(picked)


def member_row(index: int, spec: RunSpec, nominal: RunSpec, outcome: Any, margin: float) -> dict[str, Any]:
    """A recorded member's row: its outcome and how its run differs from the design's nominal one."""
    return {"member": index, "outcome": outcome.category, "height_mm": round(float(outcome.height), 1),
            "margin_mm": round(margin, 2), **shown(spec, nominal)}


def record_members(spec: RunSpec, rc: RobustConfig, picks: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, bytes]]:
    """One side-by-side recording (`pipeline.outputs.recordings.members`) of `rc.recordings` ensemble members of
    the first picked design: of its first 4 x recordings members, a mix of every outcome (`pick_members`),
    so a user sees why some land and some fall."""
    if not len(picks) or rc.recordings <= 0:
        return pd.DataFrame(), {}
    pick = picks.iloc[0]
    design = design_of(pick)
    nominal = spec.with_design(design)
    jumper = Jumper(spec)
    member_draws = draws(rc, 4 * rc.recordings)
    specs = [member(nominal, member_draws, j, rc) for j in range(4 * rc.recordings)]
    margins = np.full(len(specs), np.nan)

    def observe(i: int, run: Any, log: Any, stop: Any) -> None:
        margins[i] = landing_margin(run.spec.robot, log, stop)

    try:
        results = jumper.run_specs(specs, record=True, observe=observe)
    finally:
        jumper.close()
    usable = [j for j, (_, traj) in enumerate(results) if traj is not None and traj.t]
    chosen = [usable[k] for k in pick_members([results[j][0].category for j in usable], rc.recordings)]
    members = [Member(j, specs[j], results[j][0], results[j][1], float(margins[j]),
                      member_row(j, specs[j], nominal, results[j][0], float(margins[j]))) for j in chosen]
    if not members:
        return pd.DataFrame(), {}
    name = f"replay/robust_{pick['label']}_design_{int(pick['design_id'])}_members.rrd"
    with tempfile.TemporaryDirectory() as tmp:
        path = write_members_recording(Path(tmp) / "members.rrd", members, design, nominal,
                                       f"{pick['label']} (design {int(pick['design_id'])})")
        data = path.read_bytes()
    return members_table(members, int(pick["design_id"]), name), {name: data}
