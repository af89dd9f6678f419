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

import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from SALib.analyze import morris as morris_analyze
from SALib.sample import morris as morris_sample

from pipeline.atomic import atomic_write
from pipeline.config import StudyConfig
from pipeline.execution.runner import Runner
from pipeline.outputs.figures.canvas import save
from pipeline.outputs.markdown import markdown_table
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


def plot_effects(path: Path, table: pd.DataFrame) -> Path:
    """mu* against sigma per output (Morris's plane), and a bar chart of mu* per unknown."""
    outputs = list(METRICS)
    fig = Figure(figsize=(18, 8))
    axes = fig.subplots(2, 4)
    for ax, metric in zip(axes.ravel(), outputs, strict=False):
        sub = table[table["output"] == metric].sort_values("mu_star")
        ax.barh(sub["unknown"], sub["mu_star"], xerr=sub["sigma"].fillna(0), color="tab:blue", alpha=0.7)
        ax.set_title(f"{metric}: mu* (bar) +- sigma")
        ax.tick_params(axis="y", labelsize=7)
    ax = axes.ravel()[-1]
    sub = table[table["output"] == "mean_height"]
    ax.scatter(sub["mu_star"], sub["sigma"])
    for _, r in sub.iterrows():
        ax.annotate(r["unknown"], (r["mu_star"], r["sigma"]), fontsize=7)
    ax.set_xlabel("mu* [mm]")
    ax.set_ylabel("sigma [mm]")
    ax.set_title("mean_height: Morris plane")
    fig.tight_layout()
    save(fig, path, dpi=100)
    return path


def run_sensitivity(cfg: StudyConfig, out: Path, log=print) -> pd.DataFrame:
    """Sweep `cfg.grid` at every Morris sample point; write sensitivity.md, .csv and effects.png."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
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
    results = pd.DataFrame(rows)
    table = analyse(cfg, x, results)
    rank = ranked(table)
    atomic_write(out / "sensitivity_runs.csv", lambda tmp: results.to_csv(tmp, index=False))
    atomic_write(out / "sensitivity.csv", lambda tmp: table.to_csv(tmp, index=False))
    plot_effects(out / "effects.png", table)
    wall = time.perf_counter() - start
    write_report(out / "sensitivity.md", cfg, results, table, rank, wall)
    summary = {"sweeps": len(x), "unknowns": list(unknowns), "designs_per_sweep": int(len(result.outcomes)),
               "wall_time_s": wall, "ranking": rank["unknown"].tolist()}
    atomic_write(out / "sensitivity.json", lambda tmp: tmp.write_text(json.dumps(summary, indent=2)))
    log(f"[sensitivity] {out / 'sensitivity.md'} ({wall:.1f} s)")
    return table


def verdict(rank: pd.DataFrame, results: pd.DataFrame) -> str:
    """The screening's answer in one paragraph: the unknowns that move the outputs most, those that move none."""
    def named(rows: pd.DataFrame) -> str:
        return ", ".join(f"{r.unknown} ({r.mean_rank:.1f})" for r in rows.itertuples(index=False))

    still = rank.loc[rank[list(METRICS)].fillna(0).eq(0).all(axis=1), "unknown"].tolist()
    most = min(3, len(rank))
    text = (f"**Verdict: {named(rank.head(most))} decide the result most** (mean rank of mu* over the "
            f"{len(METRICS)} outputs; {len(rank)} unknowns screened).")
    text += (f" No effect at all on any output: {', '.join(still)}." if still else "")
    if results["successes"].max() == 0:
        text += " No sweep has a success: the ranking rests on heights and falls, not on the success count or region."
    return text


def write_report(path: Path, cfg: StudyConfig, results: pd.DataFrame, table: pd.DataFrame, rank: pd.DataFrame,
                 wall: float) -> None:
    unknowns = active_unknowns(cfg)
    lines = [
        "# Which unknowns decide the result: Morris screening", "",
        verdict(rank, results), "",
        f"Engine {cfg.sim.engine}, grid step {cfg.grid.step} mm over the box x_h {list(cfg.grid.x_h)}, y_h "
        f"{list(cfg.grid.y_h)}, x_k {list(cfg.grid.x_k)}, y_k {list(cfg.grid.y_k)} "
        f"({int(results['successes'].count())} sweeps of {len(unknowns)} unknowns, r = "
        f"{cfg.sensitivity.trajectories}, {cfg.sensitivity.levels} levels, seed {cfg.sensitivity.seed}; "
        f"wall time {wall:.0f} s).", "",
        "mu* = mean |elementary effect| of moving the unknown across its whole plausible range (unit range; "
        "categorical: equal bins), in the output's units (successes: designs; centroid, height: mm; falls: share). "
        "sigma large against mu*: the effect depends on the other unknowns (interaction) or is non-linear. "
        "Centroids are undefined for a sweep without successes: their effects use the pairs where both ends "
        "have successes (`n_effects`).", "",
        "## Ranking (mean rank of mu* over the seven outputs)", "",
        markdown_table(rank.round(4)), "",
        "## Ranges (conf/unknowns)", "",
        markdown_table(pd.DataFrame([{"unknown": n, "key": u.key,
                                      "range": str(list(u.choices)) if u.choices is not None else
                                      f"[{u.low}, {u.high}]" + (" log" if u.log else ""),
                                      "reason": u.reason} for n, u in unknowns.items()])), "",
        "## Effects per output", "",
        markdown_table(table.round(4)), "",
        "## The sweeps", "",
        f"Successes per sweep: min {results['successes'].min():.0f}, median {results['successes'].median():.0f}, "
        f"max {results['successes'].max():.0f}; mean height {results['mean_height'].min():.1f}-"
        f"{results['mean_height'].max():.1f} mm; falls {results['fall_share'].min():.1%}-"
        f"{results['fall_share'].max():.1%}. Every sweep: `sensitivity_runs.csv`.", "",
        "![effects](effects.png)", "",
    ]
    atomic_write(path, lambda tmp: tmp.write_text("\n".join(lines)))
