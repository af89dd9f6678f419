"""The ensemble of one design: its runs (members of `factors.FACTORS`), p_success with a Wilson interval,
and the sequential allocation that stops sampling a design once its interval is decided.

A design gets `first_runs` runs, then `round_runs` more per round while its interval straddles `p_min`,
up to `max_runs`; its result depends only on its own runs, never on its chunk. A row holds runs,
successes, p and interval, height quantiles, the landing margin and the failures per outcome category,
and with several dt levels the runs and successes per level (how p moves with dt, from the same runs).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, replace

import numpy as np
import pandas as pd
from scipy.stats import norm

from pipeline.config import DesignConfig, RobustConfig
from pipeline.ensembles.factors import draws, dt_factors, dt_level, member
from pipeline.execution.cache import changed_sources, code_version
from pipeline.execution.runner import ChunkJob
from pipeline.runs.simulate import designs_of, process_jumper
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import DEGENERATE, ENGINE_CRASH, FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNSTABLE
from pipeline.sim.rules import landing_margin
from pipeline.sim.spec import RunSpec

SKIP = (DEGENERATE, NO_LIFTOFF, ENGINE_CRASH)  # nominal outcomes screened out (with a too-low height)
COUNTED = (TOO_LOW, FELL, NO_LIFTOFF, UNSTABLE)  # failure kinds counted per design; the rest is "other"
COLUMNS = ["runs", "successes", "p_success", "p_low", "p_high", "height_median", "height_p05", "height_p95",
           "margin_median", "margin_p05", *(f"n_{c}" for c in COUNTED), "n_other", "decided"]


def columns(rc: RobustConfig) -> list[str]:
    """A design's row: COLUMNS, then (with several dt levels) runs and successes per level."""
    factors = dt_factors(rc)
    if len(factors) == 1:
        return list(COLUMNS)
    return [*COLUMNS, *(f"{kind}_dt{f}" for f in factors for kind in ("runs", "successes"))]


def wilson(k: np.ndarray | int, n: np.ndarray | int, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval of k successes in n runs (n = 0: [0, 1]); equals scipy's
    `binomtest(k, n).proportion_ci(method="wilson")` (tests/test_robust.py)."""
    k, n = np.asarray(k, dtype=float), np.asarray(n, dtype=float)
    z = _normal_quantile(0.5 + confidence / 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        low, high = np.clip(centre - half, 0, 1), np.clip(centre + half, 0, 1)
    empty = n == 0
    return np.where(empty, 0.0, low), np.where(empty, 1.0, high)


@functools.lru_cache(maxsize=8)
def _normal_quantile(p: float) -> float:
    return float(norm.ppf(p))  # scipy's ppf costs more than the interval itself; an ensemble asks for few p


def straddles(k: np.ndarray, n: np.ndarray, rc: RobustConfig) -> np.ndarray:
    """Undecided: the interval holds p_min (neither certainly above nor certainly below)."""
    low, high = wilson(k, n, rc.confidence)
    return (low <= rc.p_min) & (high >= rc.p_min)


def entering(outcomes: pd.DataFrame, threshold: float, rc: RobustConfig) -> pd.Series:
    """The screening rule: a design enters the ensemble if its nominal run succeeded, or unless it never
    lifted off, is degenerate, crashed, or jumped lower than threshold - screen_below or higher than threshold +
    screen_above (a band wider than the nominal heights of the paper's robot's designs with a successful run:
    docs/robust.md; tests/test_robust.py checks screened == full on the smoke grid and near the optimized robot,
    whose nominal successes jump higher)."""
    if not rc.screen:
        return pd.Series(True, index=outcomes.index)
    height = outcomes["height"]
    return (outcomes["category"] == SUCCESS) | (~outcomes["category"].isin(SKIP)
                                                & (height >= threshold - rc.screen_below)
                                                & (height <= threshold + rc.screen_above))


def run_members(jumper: Jumper, specs: list[RunSpec]) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Category, height [mm] and landing margin [mm] of each run, in one `run_specs` call."""
    margins = np.full(len(specs), np.nan)

    def observe(i, run, log, stop) -> None:
        margins[i] = landing_margin(run.spec.robot, log, stop)

    results = jumper.run_specs(specs, observe=observe)
    return [o.category for o, _ in results], np.array([o.height for o, _ in results]), margins


def summarise(categories: list[str], heights: np.ndarray, margins: np.ndarray, rc: RobustConfig) -> dict:
    """One design's row of `columns(rc)` from its runs, which are members 0..n-1 (so their dt levels are
    those of the first n Sobol rows)."""
    n = len(categories)
    k = sum(c == SUCCESS for c in categories)
    low, high = wilson(k, n, rc.confidence)
    h = heights[np.isfinite(heights)]
    m = margins[np.isfinite(margins)]
    h05, h95 = np.quantile(h, [0.05, 0.95]) if len(h) else (math.nan, math.nan)  # one call: the same values
    row = {"runs": n, "successes": k, "p_success": k / n if n else math.nan, "p_low": float(low),
           "p_high": float(high),
           "height_median": float(np.median(h)) if len(h) else math.nan,
           "height_p05": float(h05), "height_p95": float(h95),
           "margin_median": float(np.median(m)) if len(m) else math.nan,
           "margin_p05": float(np.quantile(m, 0.05)) if len(m) else math.nan}
    for c in COUNTED:
        row[f"n_{c}"] = sum(x == c for x in categories)
    row["n_other"] = n - k - sum(row[f"n_{c}"] for c in COUNTED)
    row["decided"] = not bool(straddles(np.array([k]), np.array([n]), rc)[0])
    factors = dt_factors(rc)
    if len(factors) > 1:
        levels = [dt_level(u, rc) for u in draws(rc, n)["timestep"]]
        for i, f in enumerate(factors):
            mine = [c for c, level in zip(categories, levels, strict=True) if level == i]
            row[f"runs_dt{f}"] = len(mine)
            row[f"successes_dt{f}"] = sum(c == SUCCESS for c in mine)
    return row


def ensemble(jumper: Jumper, designs: list[DesignConfig], rc: RobustConfig) -> list[dict]:
    """Each design's ensemble row, sampled sequentially (or, with `sequential=false`, max_runs each)."""
    member_draws = draws(rc, rc.max_runs)
    nominal = [jumper.spec.with_design(d) for d in designs]
    runs: list[tuple[list[str], list[float], list[float]]] = [([], [], []) for _ in designs]
    target = rc.first_runs if rc.sequential else rc.max_runs
    active = list(range(len(designs)))
    while active:
        specs, owner = [], []
        for i in active:
            for j in range(len(runs[i][0]), target):
                specs.append(member(nominal[i], member_draws, j, rc))
                owner.append(i)
        categories, heights, margins = run_members(jumper, specs)
        for i, c, h, m in zip(owner, categories, heights, margins, strict=True):
            runs[i][0].append(c)
            runs[i][1].append(float(h))
            runs[i][2].append(float(m))
        if target >= rc.max_runs:
            break
        k = np.array([sum(c == SUCCESS for c in runs[i][0]) for i in active])
        n = np.array([len(runs[i][0]) for i in active])
        active = [i for i, s in zip(active, straddles(k, n, rc), strict=True) if s]
        target = min(rc.max_runs, target + rc.round_runs)
    return [summarise(c, np.array(h), np.array(m), rc) for c, h, m in runs]


def robust_chunk(rc: RobustConfig, spec: RunSpec, designs: pd.DataFrame) -> pd.DataFrame:
    """What a worker runs: the ensemble rows (COLUMNS) of a chunk of designs, keyed by their columns."""
    rows = ensemble(process_jumper(spec), designs_of(designs), rc)
    return pd.concat([designs.reset_index(drop=True), pd.DataFrame(rows, columns=columns(rc))], axis=1)


def crash_rows(rc: RobustConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """What `robust_chunk` would have returned for designs that crashed their worker twice: no runs."""
    row = summarise([], np.empty(0), np.empty(0), rc)
    return pd.concat([designs.reset_index(drop=True), pd.DataFrame([row] * len(designs), columns=columns(rc))],
                     axis=1)


def simulation_part(rc: RobustConfig) -> dict:
    """The robust settings the ensemble rows depend on (not the tolerance, plot or recording settings)."""
    data = asdict(rc)
    for key in ("enabled", "chunk_size", "tolerance_rhos", "tolerance_runs", "recordings", "refine", "refine_runs"):
        data.pop(key)
    for key in ("mass_rel", "crouch_tol"):  # a factor added later and not varied keeps the cached ensembles
        if not data[key]:
            data.pop(key)
    return data


def _with_success(table: pd.DataFrame) -> int:
    return int((table["successes"] > 0).sum())


def _crashed(table: pd.DataFrame) -> int:
    return int((table["runs"] == 0).sum())


def ensemble_job(spec: RunSpec, rc: RobustConfig) -> ChunkJob:
    """The runner's job for the ensembles of designs under `spec` and `rc` (crash retries, progress,
    resume and per-chunk caching as for the simulate stage)."""
    engine = str(spec.physics.engine)
    return ChunkJob(fn=functools.partial(robust_chunk, rc, spec), version=code_version(__name__, engine),
                    key=("robust", spec.sweep_key(), simulation_part(rc)), columns=columns(rc),
                    crashed=functools.partial(crash_rows, rc), crashed_label="no runs (runs 0)",
                    count=_with_success, count_label="with a success", crashes=_crashed, unit="design",
                    changed=functools.partial(changed_sources, __name__, engine))


def tolerance_curve(jumper: Jumper, design: DesignConfig, rc: RobustConfig) -> pd.DataFrame:
    """p_success and Wilson interval per pulley tolerance rho (rc.tolerance_rhos, mm), the other factors as
    configured; the same Sobol members at every rho (common random numbers), all runs in one call."""
    member_draws = draws(rc, rc.tolerance_runs)
    nominal = jumper.spec.with_design(design)
    specs = []
    for rho in rc.tolerance_rhos:
        at_rho = replace(rc, pulley_tol=rho)
        specs += [member(nominal, member_draws, j, at_rho) for j in range(rc.tolerance_runs)]
    categories, _, _ = run_members(jumper, specs)
    n = rc.tolerance_runs
    rows = []
    for r, rho in enumerate(rc.tolerance_rhos):
        k = sum(c == SUCCESS for c in categories[r * n:(r + 1) * n])
        low, high = wilson(k, n, rc.confidence)
        rows.append({"rho": rho, "runs": n, "successes": k, "p_success": k / n, "p_low": float(low),
                     "p_high": float(high)})
    return pd.DataFrame(rows)


def tolerance_radius(curve: pd.DataFrame, p_min: float) -> tuple[float, float]:
    """(certified, estimated) radius [mm]: the largest rho up to which every smaller rho tried keeps p_low
    (certified) or p_success (estimated) above p_min; NaN if even the smallest (rho 0: exact pulleys, the
    other factors still drawn) does not."""
    def largest(column: str) -> float:
        ok = math.nan
        for rho, value in zip(curve["rho"], curve[column], strict=True):
            if value <= p_min:
                break
            ok = float(rho)
        return ok
    return largest("p_low"), largest("p_success")
