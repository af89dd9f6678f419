"""Stage: robust designs -- each design's probability of success under the physics the paper leaves open.

Every design that may succeed is simulated as an ensemble: run j of every design has the same
perturbation u_j (row j of one scrambled Sobol sequence, seeded by `robust.seed`: common random numbers,
so designs and seeds compare member by member), mapped to its pulleys (+- pulley_tol per coordinate),
wire tension (+- tension_rel), ground friction (uniform in `friction`) and the wire's fixed ends P0a,
P3a (+- wire_end_tol per coordinate) and, with several `dt_factors`, the timestep sim.dt / factor (one
more Sobol dimension picks the level; with two levels every 2 consecutive members hold one of each, so
a design's runs are balanced). With one level (`dt_factors: [1]`) the sequence has no dt dimension: the
other factors' columns, and every result, are those of the code before dt became a factor
(tests/test_robust.py). Each run is a full simulation of its own `RunSpec`; the runs of a chunk's
designs go to `Jumper.run_specs` together, one call per round, so MuJoCo runs those of one timestep
side by side on one engine (only pulleys, wire ends, tension and friction differ: no model rebuild).

Sequential allocation: a design gets `first_runs` runs, then `round_runs` more per round for as long as
its Wilson interval straddles `p_min` and it has fewer than `max_runs`. A design's result depends only
on its own runs, never on its chunk.

Per design: runs, successes, p_success, Wilson interval, jump height quantiles, the landing margin
(`pipeline.sim.rules.landing_margin`: smallest body clearance after touch-down, mm) and the failure
counts per outcome category (why runs fail: too low, or the landing); with several dt levels also the
runs and successes per level (`runs_dt2`, `successes_dt2`, ...: how p moves with dt, from the same runs).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, replace

import numpy as np
import pandas as pd
from scipy.stats import norm, qmc

from pipeline.config import DesignConfig, JumpConfig, RobustConfig
from pipeline.model.design import PARAMETERS
from pipeline.model.robot import MM
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import DEGENERATE, ENGINE_CRASH, FELL, NO_LIFTOFF, SUCCESS, TOO_LOW, UNSTABLE
from pipeline.sim.rules import landing_margin
from pipeline.sim.spec import RunSpec
from pipeline.study.cache import changed_sources, code_version
from pipeline.study.runner import ChunkJob
from pipeline.study.stages.simulate import process_jumper, simulation_key

FACTORS = ("dx_h", "dy_h", "dx_k", "dy_k", "tension", "friction", "dx_p0a", "dy_p0a", "dx_p3a", "dy_p3a")
DT_DIMENSION = len(FACTORS)  # the Sobol column that picks a member's dt level (only with several levels)
SKIP = (DEGENERATE, NO_LIFTOFF, ENGINE_CRASH)  # nominal outcomes screened out (with a too-low height)
COUNTED = (TOO_LOW, FELL, NO_LIFTOFF, UNSTABLE)  # failure kinds counted per design; the rest is "other"
COLUMNS = ["runs", "successes", "p_success", "p_low", "p_high", "height_median", "height_p05", "height_p95",
           "margin_median", "margin_p05", *(f"n_{c}" for c in COUNTED), "n_other", "decided"]


def dt_factors(rc: RobustConfig) -> list[int]:
    """The timestep divisors of the ensemble (sim.dt / factor), checked: distinct integers >= 1."""
    factors = [int(f) for f in rc.dt_factors]
    if not factors or any(f < 1 or f != g for f, g in zip(factors, rc.dt_factors, strict=True)) \
            or len(set(factors)) != len(factors):
        raise ValueError(f"robust.dt_factors must be distinct integers >= 1 (divisors of sim.dt), got {rc.dt_factors}")
    return factors


def columns(rc: RobustConfig) -> list[str]:
    """A design's row: COLUMNS, then (with several dt levels) runs and successes per level."""
    factors = dt_factors(rc)
    if len(factors) == 1:
        return list(COLUMNS)
    return [*COLUMNS, *(f"{kind}_dt{f}" for f in factors for kind in ("runs", "successes"))]


def sobol(rc: RobustConfig, n: int) -> np.ndarray:
    """The first n ensemble members' perturbations (n x len(FACTORS), + 1 column for the dt level with
    several levels) in [0, 1): scrambled Sobol, seeded."""
    m = max(0, math.ceil(math.log2(max(n, 1))))
    d = len(FACTORS) + (len(dt_factors(rc)) > 1)
    return _sobol_points(d, int(rc.seed), m)[:n]


@functools.lru_cache(maxsize=16)
def _sobol_points(d: int, seed: int, m: int) -> np.ndarray:
    """2^m scrambled Sobol points, read-only: drawing them costs ~0.7 ms, more than a run's bookkeeping,
    and every design's row needs them again (`summarise`)."""
    points = qmc.Sobol(d=d, scramble=True, seed=seed).random_base2(m)
    points.flags.writeable = False
    return points


def dt_level(u: np.ndarray, rc: RobustConfig) -> int:
    """Index into `dt_factors` of member u (0 with one level)."""
    factors = dt_factors(rc)
    return 0 if len(factors) == 1 else min(int(u[DT_DIMENSION] * len(factors)), len(factors) - 1)


def member_spec(base: RunSpec, design: DesignConfig, u: np.ndarray, rc: RobustConfig,
                pulley_tol: float | None = None) -> RunSpec:
    """The run of ensemble member u (one row of `sobol`) for a design; `pulley_tol` [mm] overrides rc's.
    The member's timestep is base.dt / its dt factor (`base` is the configuration's spec at sim.dt)."""
    tol = (rc.pulley_tol if pulley_tol is None else pulley_tol) * MM
    d = (2.0 * u - 1.0)  # in [-1, 1)
    p1a = ((design.x_h * MM) + d[0] * tol, (design.y_h * MM) + d[1] * tol)
    p2a = ((design.x_k * MM) + d[2] * tol, (design.y_k * MM) + d[3] * tol)
    lo, hi = rc.friction
    end = rc.wire_end_tol * MM
    p0a = (base.robot.p0a[0] + d[6] * end, base.robot.p0a[1] + d[7] * end)
    p3a = (base.robot.p3a[0] + d[8] * end, base.robot.p3a[1] + d[9] * end)
    physics = replace(base.physics, friction=float(lo + u[5] * (hi - lo)))
    factor = dt_factors(rc)[dt_level(u, rc)]
    if factor != 1:
        physics = replace(physics, dt=base.physics.dt / factor)
    return replace(base, p1a=p1a, p2a=p2a, p0a=p0a, p3a=p3a, tension=base.tension * (1.0 + d[4] * rc.tension_rel),
                   physics=physics)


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
    return float(norm.ppf(p))  # scipy's ppf costs ~0.1 ms a call; an ensemble asks for the same few p


def straddles(k: np.ndarray, n: np.ndarray, rc: RobustConfig) -> np.ndarray:
    """Undecided: the interval holds p_min (neither certainly above nor certainly below)."""
    low, high = wilson(k, n, rc.confidence)
    return (low <= rc.p_min) & (high >= rc.p_min)


def entering(outcomes: pd.DataFrame, threshold: float, rc: RobustConfig) -> pd.Series:
    """The screening rule: a design enters the ensemble unless its nominal run never lifted off, is
    degenerate, crashed, or jumped lower than threshold - screen_below or higher than threshold +
    screen_above. Measured (MuJoCo, 7.5 mm grid, every design given the full 64-run ensemble): the 20
    designs with any successful run had nominal heights 186-229 mm, well inside 175-300 mm (README);
    tests/test_robust.py checks screened == full on the smoke grid."""
    if not rc.screen:
        return pd.Series(True, index=outcomes.index)
    height = outcomes["height"]
    return (~outcomes["category"].isin(SKIP) & (height >= threshold - rc.screen_below)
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
        levels = [dt_level(row, rc) for row in sobol(rc, n)]
        for i, f in enumerate(factors):
            mine = [c for c, level in zip(categories, levels, strict=True) if level == i]
            row[f"runs_dt{f}"] = len(mine)
            row[f"successes_dt{f}"] = sum(c == SUCCESS for c in mine)
    return row


def ensemble(jumper: Jumper, designs: list[DesignConfig], rc: RobustConfig) -> list[dict]:
    """Each design's ensemble row, sampled sequentially (or, with `sequential=false`, max_runs each)."""
    u = sobol(rc, rc.max_runs)
    base = jumper.spec
    runs: list[tuple[list[str], list[float], list[float]]] = [([], [], []) for _ in designs]
    target = rc.first_runs if rc.sequential else rc.max_runs
    active = list(range(len(designs)))
    while active:
        specs, owner = [], []
        for i in active:
            for j in range(len(runs[i][0]), target):
                specs.append(member_spec(base, designs[i], u[j], rc))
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


def robust_chunk(rc: RobustConfig, cfg: JumpConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """What a worker runs: the ensemble rows (COLUMNS) of a chunk of designs, keyed by their columns."""
    chunk = [DesignConfig(*(float(getattr(row, p)) for p in PARAMETERS)) for row in designs.itertuples(index=False)]
    rows = ensemble(process_jumper(cfg), chunk, rc)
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
    return data


def _with_success(table: pd.DataFrame) -> int:
    return int((table["successes"] > 0).sum())


def _crashed(table: pd.DataFrame) -> int:
    return int((table["runs"] == 0).sum())


def ensemble_job(cfg: JumpConfig, rc: RobustConfig) -> ChunkJob:
    """The runner's job for the ensembles of designs under `cfg` and `rc` (crash retries, progress,
    resume and per-chunk caching as for the simulate stage)."""
    engine = str(cfg.sim.engine)
    return ChunkJob(fn=functools.partial(robust_chunk, rc, cfg), version=code_version(__name__, engine),
                    key=("robust", simulation_key(cfg), simulation_part(rc)), columns=columns(rc),
                    crashed=functools.partial(crash_rows, rc), crashed_label="no runs (runs 0)",
                    count=_with_success, count_label="with a success", crashes=_crashed, unit="design",
                    changed=functools.partial(changed_sources, __name__, engine))


def tolerance_curve(jumper: Jumper, design: DesignConfig, rc: RobustConfig) -> pd.DataFrame:
    """p_success and Wilson interval per pulley tolerance rho (rc.tolerance_rhos, mm), the other factors as
    configured; the same Sobol members at every rho (common random numbers), all runs in one call."""
    u = sobol(rc, rc.tolerance_runs)
    specs = [member_spec(jumper.spec, design, row, rc, pulley_tol=rho) for rho in rc.tolerance_rhos for row in u]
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
