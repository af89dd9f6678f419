"""The tolerance margin of one robot: its p_success in each engine as every range of the robust group is
scaled by s (the same Sobol members at every s and in every engine: common random numbers), the scale at
which the Wilson lower bound falls below p_min, and which factor the failures come from.

Scaling: pulleys, wire ends, tension, masses and crouch by s about their nominal value, friction about the
middle of its range (clipped at 0); the timestep levels stay (a numerical, not a workshop, tolerance).
Attribution, from the runs at s = 1: per factor, how far each member lies from nominal in that factor
(d = the largest |2u - 1| over its columns, 0..1); the p of the members with d <= 1/2 (as if its range
were halved, the others as drawn) against all, and the first-order share of the success flag's variance
explained by d in quartile bins (a correlation ratio, eta^2).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from pipeline.config import ExecutorConfig, OptimizeStudyConfig, RobustConfig
from pipeline.ensembles.ensemble import run_members, wilson
from pipeline.ensembles.factors import FACTORS, draws, member
from pipeline.execution.executor import map_chunks
from pipeline.runs.simulate import process_jumper
from pipeline.sim.engine_specs import engine_sim
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.spec import RunSpec, run_spec

CHUNK_RUNS = 64  # members per worker task
UNSCALED = ("timestep",)  # factors whose range s leaves alone


def scaled(rc: RobustConfig, s: float) -> RobustConfig:
    """The robust group with every workshop range scaled by s (s = 1: `rc` itself)."""
    lo, hi = rc.friction
    shrink = (hi - lo) / 2 * (1 - s)  # each end towards the middle (s < 1) or away from it
    return replace(rc, pulley_tol=rc.pulley_tol * s, wire_end_tol=rc.wire_end_tol * s,
                   tension_rel=min(rc.tension_rel * s, 0.999), friction=[max(lo + shrink, 0.0), hi - shrink],
                   mass_rel=min(rc.mass_rel * s, 0.999), crouch_tol=rc.crouch_tol * s)


def _chunk(specs: list[RunSpec]) -> list[str]:
    """What a worker runs: the category of each run."""
    return run_members(process_jumper(specs[0]), specs)[0]


def margin_runs(specs: dict[str, RunSpec], rc: RobustConfig, scales: Sequence[float], runs: int,
                executor: ExecutorConfig, log: Callable[[str], None] = print) -> pd.DataFrame:
    """One row per (engine, scale, member): the member's success, members 0..runs-1 of `rc.seed`."""
    columns = draws(rc, runs)
    rows = []
    for engine, nominal in specs.items():
        for s in scales:
            at = scaled(rc, s)
            members = [member(nominal, columns, j, at) for j in range(runs)]
            log(f"margin: {engine}, ranges x {s:g}, {runs} runs")
            pieces = map_chunks(_chunk, [members[a:a + CHUNK_RUNS] for a in range(0, runs, CHUNK_RUNS)], executor)
            categories = [c for piece in pieces for c in piece]
            rows += [{"engine": engine, "scale": float(s), "member": j, "category": c, "success": c == SUCCESS}
                     for j, c in enumerate(categories)]
    return pd.DataFrame(rows)


def margin_table(members: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """p_success with its Wilson interval per (engine, scale)."""
    table = members.groupby(["engine", "scale"], sort=False).agg(runs=("success", "size"),
                                                                 successes=("success", "sum")).reset_index()
    low, high = wilson(table["successes"].to_numpy(), table["runs"].to_numpy(), confidence)
    table["p_success"] = table["successes"] / table["runs"]
    table["p_low"], table["p_high"] = low, high
    return table


def margin_scale(table: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Per engine: the largest scale tried up to which every smaller one keeps p_low above p_min (NaN: not
    even the smallest), and the first at which it falls to p_min or below (NaN: none tried)."""
    rows = []
    for engine, part in table.groupby("engine", sort=False):
        part = part.sort_values("scale")
        below = part[part["p_low"] <= p_min]
        first = float(below["scale"].iloc[0]) if len(below) else math.nan
        kept = part[part["scale"] < first] if len(below) else part
        rows.append({"engine": engine, "holds_up_to": float(kept["scale"].max()) if len(kept) else math.nan,
                     "falls_at": first})
    return pd.DataFrame(rows)


def distance(rc: RobustConfig, runs: int) -> dict[str, np.ndarray]:
    """Per varied, scaled factor, and per column of a factor of several (`name[i]`, in the order its `vary`
    reads them: pulleys x_h, y_h, x_k, y_k; wire ends P0a x, y, P3a x, y; masses trunk, thigh, shank, foot;
    crouch hip, knee, ankle): each member's distance from nominal in it (0..1)."""
    columns = draws(rc, runs)
    out: dict[str, np.ndarray] = {}
    for f in FACTORS:
        if f.name in UNSCALED or not f.columns(rc):
            continue
        d = np.abs(2 * columns[f.name] - 1)
        out[f.name] = d.max(axis=1)
        if d.shape[1] > 1:
            out |= {f"{f.name}[{i}]": d[:, i] for i in range(d.shape[1])}
    return out


def attribution(members: pd.DataFrame, rc: RobustConfig, confidence: float = 0.95) -> pd.DataFrame:
    """Per engine and factor, from the runs at scale 1: p of the members within half the factor's range
    (with its interval), the gain over all members, and eta^2 of the success flag on d's quartiles."""
    rows = []
    for engine, part in members[members["scale"] == 1.0].groupby("engine", sort=False):
        part = part.sort_values("member")
        y = part["success"].to_numpy(dtype=float)
        n = len(y)
        for name, d in distance(rc, n).items():
            inside = d <= 0.5
            k, m = int(y[inside].sum()), int(inside.sum())
            low, high = wilson(k, m, confidence)
            bins = np.minimum((np.argsort(np.argsort(d)) * 4) // n, 3)
            means = np.array([y[bins == b].mean() for b in range(4)])
            counts = np.array([(bins == b).sum() for b in range(4)])
            total = y.var()
            eta2 = float((counts * (means - y.mean()) ** 2).sum() / n / total) if total > 0 else 0.0
            rows.append({"engine": engine, "factor": name, "runs_within_half": m,
                         "p_within_half": k / m if m else math.nan, "p_low_within_half": float(low),
                         "p_high_within_half": float(high), "p_all": y.mean(),
                         "gain_if_halved": (k / m - y.mean()) if m else math.nan, "eta2": eta2})
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class MarginResults:
    """What the margin's report reads: the members run, p per (engine, scale), where p_low falls, the factors."""

    cfg: OptimizeStudyConfig  # its robust group seeded by `margin.seed`: the members run
    members: pd.DataFrame  # one row per (engine, scale, member)
    table: pd.DataFrame  # `margin_table`
    scales: pd.DataFrame  # `margin_scale`
    factors: pd.DataFrame  # `attribution`
    command: str  # the command line that ran it, quoted by the report


def run_margin(cfg: OptimizeStudyConfig, command: str, log: Callable[[str], None] = print) -> MarginResults:
    """The robot's members in each of `margin.engines` (each with its own settings, at sim.dt) at every scale."""
    m, rc = cfg.margin, replace(cfg.robust, seed=cfg.margin.seed)
    specs = {str(e): run_spec(cfg if str(e) == str(cfg.sim.engine) else
                              replace(cfg, sim=engine_sim(str(e), cfg.sim.dt))) for e in m.engines}
    members = margin_runs(specs, rc, [float(s) for s in m.scales], m.runs, cfg.executor, log)
    table = margin_table(members, rc.confidence)
    return MarginResults(replace(cfg, robust=rc), members, table, margin_scale(table, rc.p_min),
                         attribution(members, rc, rc.confidence), command)
