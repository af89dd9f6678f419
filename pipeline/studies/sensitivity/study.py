"""Global screening of the paper's unknowns: Morris elementary effects (SALib) on a coarse grid.

Why Morris and not Regional Sensitivity Analysis: RSA splits the *settings* into those that give some
behaviour and those that do not, which needs a binary or thresholded output per setting and many settings
to fill both groups; our outputs per setting are a whole sweep (a count, a centroid, a height, a share), and
the unknowns mix continuous and categorical kinds. Morris needs only r (k + 1) sweeps for k unknowns, ranks
every unknown on every output, and its sigma tells interaction/non-linearity apart from a plain trend.
Every unknown is moved on its unit range (categorical: equal bins), so mu* is "how much the output
changes when the unknown crosses its plausible range", comparable across unknowns of any kind.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd
from SALib.analyze import morris as morris_analyze
from SALib.sample import morris as morris_sample

from pipeline.config import StudyConfig
from pipeline.execution.runner import Runner
from pipeline.unknowns import METRICS, active_unknowns, apply, from_unit, sweep


def problem(cfg: StudyConfig) -> dict:
    names = list(active_unknowns(cfg))
    return {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}


def samples(cfg: StudyConfig) -> np.ndarray:
    s = cfg.sensitivity
    return morris_sample.sample(problem(cfg), N=s.trajectories, num_levels=s.levels, seed=s.seed)


def elementary_effects(x: np.ndarray, y: np.ndarray, k: int) -> list[list[float]]:
    """Per unknown, the elementary effects (y_{j+1} - y_j) / dx_i along each Morris trajectory (rows
    j, j+1 of a trajectory differ in exactly one unknown i); pairs with a NaN output are left out."""
    effects: list[list[float]] = [[] for _ in range(k)]
    for t in range(len(x) // (k + 1)):
        for j in range(t * (k + 1), (t + 1) * (k + 1) - 1):
            d = x[j + 1] - x[j]
            i = int(np.argmax(np.abs(d)))
            if np.isfinite(y[j]) and np.isfinite(y[j + 1]):
                effects[i].append(float((y[j + 1] - y[j]) / d[i]))
    return effects


def analyse(cfg: StudyConfig, x: np.ndarray, results: pd.DataFrame) -> pd.DataFrame:
    """mu* (mean |EE|), mu, sigma per unknown and output; SALib's estimates where the output has no NaN
    (then they equal ours), our NaN-skipping ones otherwise (the centroid of an empty success set)."""
    prob = problem(cfg)
    rows = []
    for metric in METRICS:
        y = results[metric].to_numpy(dtype=float)
        effects = elementary_effects(x, y, prob["num_vars"])
        salib = None
        if np.all(np.isfinite(y)):
            salib = morris_analyze.analyze(prob, x, y, num_levels=cfg.sensitivity.levels, print_to_console=False)
        for i, name in enumerate(prob["names"]):
            ee = np.array(effects[i])
            row = {"output": metric, "unknown": name, "n_effects": len(ee),
                   "mu_star": float(np.abs(ee).mean()) if len(ee) else math.nan,
                   "mu": float(ee.mean()) if len(ee) else math.nan,
                   "sigma": float(ee.std(ddof=1)) if len(ee) > 1 else math.nan}
            if salib is not None:
                row["mu_star"], row["mu"], row["sigma"] = (float(salib["mu_star"][i]), float(salib["mu"][i]),
                                                           float(salib["sigma"][i]))
            rows.append(row)
    table = pd.DataFrame(rows)
    # rank within each output; the overall rank is by mean rank over the outputs
    table["rank"] = table.groupby("output")["mu_star"].rank(ascending=False, method="min")
    return table


def ranked(table: pd.DataFrame) -> pd.DataFrame:
    """One row per unknown: mu* per output and the mean rank over the outputs, best first."""
    wide = table.pivot(index="unknown", columns="output", values="mu_star")[list(METRICS)]
    wide["mean_rank"] = table.groupby("unknown")["rank"].mean()
    return wide.sort_values("mean_rank").reset_index()


@dataclass(frozen=True)
class SensitivityResults:
    """The screening: every sweep's setting and outputs, the effects per unknown and output, the ranking."""

    cfg: StudyConfig
    runs: pd.DataFrame  # one row per sweep: its setting (set_*), its outputs (METRICS), seconds
    table: pd.DataFrame  # `analyse`: mu*, mu, sigma per (output, unknown)
    rank: pd.DataFrame  # `ranked`
    designs_per_sweep: int
    wall_time_s: float


def run_sensitivity(cfg: StudyConfig, log=print) -> SensitivityResults:
    """Sweep `cfg.grid` at every Morris sample point and the effects of the unknowns on its outputs."""
    start = time.perf_counter()
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log)
    unknowns = active_unknowns(cfg)
    x = samples(cfg)
    log(f"[sensitivity] {len(unknowns)} unknowns, {len(x)} sweeps (Morris r={cfg.sensitivity.trajectories})")
    rows = []
    for j, point in enumerate(x):
        setting = {name: from_unit(u, v) for (name, u), v in zip(unknowns.items(), point, strict=True)}
        t0 = time.perf_counter()
        result = sweep(runner, apply(cfg, setting), f"sweep {j + 1}/{len(x)}", cfg.calibrate.sweep_chunk)
        rows.append({"sweep": j, **{f"set_{k}": v for k, v in setting.items()}, **result.metrics,
                     "seconds": time.perf_counter() - t0})
        m = result.metrics
        log(f"[sensitivity] {j + 1}/{len(x)}: {int(m['successes'])} successes, mean height "
            f"{m['mean_height']:.1f} mm, falls {m['fall_share']:.1%} ({rows[-1]['seconds']:.1f} s)")
    runs = pd.DataFrame(rows)
    table = analyse(cfg, x, runs)
    return SensitivityResults(cfg, runs, table, ranked(table), int(len(result.outcomes)), time.perf_counter() - start)
