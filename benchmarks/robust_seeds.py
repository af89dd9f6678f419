"""Checks of the robust stage, on any grid and engine, printed as one JSON document.

    python benchmarks/robust_seeds.py screen  [overrides]   # full ensemble (no screening, no sequential
                                                            # stopping) vs the default: equal robust sets?
                                                            # largest nominal-height gap of any success
    python benchmarks/robust_seeds.py seeds   [overrides]   # robust.seed=0 vs 1: Fisher share, Jaccard, (c)
    python benchmarks/robust_seeds.py dt      [overrides]   # dt vs dt/2: Fisher share on p_success (with
                                                            # robust=fixed_dt: each ensemble at one dt)
    python benchmarks/robust_seeds.py engines [overrides]   # pybullet vs mujoco: Jaccard of robust sets/means

e.g. `python benchmarks/robust_seeds.py seeds sim=mujoco grid=coarse`. Uses the study's cache
(JUMPWIRE_CACHE), so chunks are shared with `python -m pipeline` runs of the same settings.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import replace

import numpy as np
import pandas as pd
from omegaconf import OmegaConf
from scipy.stats import fisher_exact

from pipeline.cli import compose_config
from pipeline.config import PipelineConfig
from pipeline.ensembles.ensemble import entering
from pipeline.ensembles.ranking import best_designs, robust_set
from pipeline.execution.runner import Runner
from pipeline.model.design import DESIGN_COLUMNS, make_grid
from pipeline.runs.cluster import cluster, table2
from pipeline.runs.simulate import simulate
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep.robust.stages import refine, simulate_ensembles


def setup(overrides: list[str]) -> tuple[PipelineConfig, Runner, pd.DataFrame]:
    cfg: PipelineConfig = OmegaConf.to_object(compose_config("pipeline", overrides))
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, log=lambda m: print(m, file=sys.stderr))
    outcomes = simulate(runner, "simulate", run_spec(cfg).sweep_key(), make_grid(cfg.grid))
    return cfg, runner, outcomes


def at(cfg: PipelineConfig, factor: int):
    """The sweep's run specification at dt / factor."""
    spec = run_spec(cfg).sweep_key()
    return spec.with_dt(spec.dt / factor)


def ensembles(cfg: PipelineConfig, runner: Runner, outcomes: pd.DataFrame, name: str, dt: float | None = None,
              **robust) -> pd.DataFrame:
    """The robust stage's table (screened, sequential, refined), as the robust stages compute it."""
    rc = replace(cfg.robust, **robust)
    designs = outcomes.loc[entering(outcomes, cfg.outcome.height_threshold, rc), DESIGN_COLUMNS]
    spec = run_spec(cfg).sweep_key()
    spec = spec if dt is None else spec.with_dt(dt)
    table = simulate_ensembles(runner, name, spec, rc, designs.reset_index(drop=True))
    return refine(runner, spec, rc, table)


def jaccard(a: set, b: set) -> float:
    return len(a & b) / len(a | b) if a | b else float("nan")


def fisher_share(a: pd.DataFrame, b: pd.DataFrame) -> tuple[float, int, int]:
    """Share of the designs in both tables whose two p estimates differ at 5 % (two-sided Fisher)."""
    both = a.merge(b, on="design_id", suffixes=("_a", "_b"))
    differ = 0
    for r in both.itertuples(index=False):
        table = [[r.successes_a, r.runs_a - r.successes_a], [r.successes_b, r.runs_b - r.successes_b]]
        if (r.successes_a or r.successes_b) and fisher_exact(table).pvalue < 0.05:
            differ += 1
    return (differ / len(both) if len(both) else float("nan")), differ, len(both)


def screen(overrides: list[str]) -> dict:
    cfg, runner, outcomes = setup(overrides)
    t0 = time.perf_counter()
    full = ensembles(cfg, runner, outcomes, "robust full", screen=False, sequential=False)
    t_full = time.perf_counter() - t0
    t0 = time.perf_counter()
    fast = ensembles(cfg, runner, outcomes, "robust screened")
    t_fast = time.perf_counter() - t0
    p_min, threshold = cfg.robust.p_min, cfg.outcome.height_threshold
    nominal = full.merge(outcomes[["design_id", "category", "height"]], on="design_id")
    wins = nominal[nominal["successes"] > 0]
    return {"designs": len(outcomes), "entered_screened": len(fast), "runs_full": int(full["runs"].sum()),
            "runs_screened": int(fast["runs"].sum()), "time_full_s": t_full, "time_screened_s": t_fast,
            "time_simulate_s": runner.timings["simulate"],
            "robust_full": sorted(robust_set(full, p_min)["design_id"].tolist()),
            "robust_screened": sorted(robust_set(fast, p_min)["design_id"].tolist()),
            "equal": set(robust_set(full, p_min)["design_id"]) == set(robust_set(fast, p_min)["design_id"]),
            "designs_with_a_success": len(wins),
            "their_nominal_categories": wins["category"].value_counts().to_dict(),
            "largest_gap_below_threshold_mm": float((threshold - wins["height"]).max()) if len(wins) else None,
            "nominal_height_range_of_successes_mm": [float(wins["height"].min()), float(wins["height"].max())]
            if len(wins) else None,
            "skipped_with_a_success": int((~wins["design_id"].isin(fast["design_id"])).sum())}


def seeds(overrides: list[str]) -> dict:
    cfg, runner, outcomes = setup(overrides)
    t0 = time.perf_counter()
    a = ensembles(cfg, runner, outcomes, "robust seed 0", seed=0)
    t_a = time.perf_counter() - t0
    b = ensembles(cfg, runner, outcomes, "robust seed 1", seed=1)
    p_min = cfg.robust.p_min
    share, differ, n = fisher_share(a, b)
    ra, rb = set(robust_set(a, p_min)["design_id"]), set(robust_set(b, p_min)["design_id"])
    rec = best_designs(a, 5)
    # (c) against the other seed's own rows (refined if among its best), and, stricter, against its full
    # refine_runs ensemble at the same designs
    other = b.set_index("design_id")
    strict = simulate_ensembles(runner, "robust seed 1 at seed 0's best", run_spec(cfg).sweep_key(), replace(
        cfg.robust, seed=1, sequential=False, max_runs=cfg.robust.refine_runs),
        rec[DESIGN_COLUMNS].sort_values("design_id").reset_index(drop=True)).set_index("design_id")
    inside = [{"design_id": int(r.design_id), "p_seed0": r.p_success, "runs_seed0": int(r.runs),
               "p_seed1": float(other.loc[r.design_id, "p_success"]), "runs_seed1": int(other.loc[r.design_id, "runs"]),
               "strict_seed1": [float(strict.loc[r.design_id, c]) for c in ("p_success", "p_low", "p_high")],
               "strict_inside": bool(strict.loc[r.design_id, "p_low"] <= r.p_success
                                     <= strict.loc[r.design_id, "p_high"]),
               "seed1_interval": [float(other.loc[r.design_id, "p_low"]), float(other.loc[r.design_id, "p_high"])],
               "inside": bool(other.loc[r.design_id, "p_low"] <= r.p_success <= other.loc[r.design_id, "p_high"])}
              for r in rec.itertuples(index=False)]
    return {"designs": len(outcomes), "entered": len(a), "runs_seed0": int(a["runs"].sum()),
            "time_simulate_s": runner.timings["simulate"], "time_robust_seed0_s": t_a,
            "ratio_robust_to_simulate": t_a / runner.timings["simulate"],
            "a_fisher_share": share, "differ": differ, "compared": n,
            "robust_seed0": len(ra), "robust_seed1": len(rb), "b_jaccard": jaccard(ra, rb),
            "top5_seed1": best_designs(b, 5)[["design_id", "runs", "successes", "p_success", "p_low"]].to_dict(
                orient="records"),
            "c_recommended": inside, "best_p_seed0": float(a["p_success"].max()) if len(a) else None,
            "best_p_low_seed0": float(a["p_low"].max()) if len(a) else None}


def dt(overrides: list[str]) -> dict:
    cfg, runner, outcomes = setup(overrides)
    a = ensembles(cfg, runner, outcomes, "robust dt")
    designs = a.loc[a["successes"] > 0, DESIGN_COLUMNS]  # where p_success can differ from 0 at all
    rc = cfg.robust
    half = simulate_ensembles(runner, "robust dt/2", at(cfg, 2), rc,
                              designs.reset_index(drop=True))
    share, differ, n = fisher_share(a[a["design_id"].isin(designs["design_id"])], half)
    # designs with no success at dt: a sample at dt/2 too (does dt/2 find successes where dt has none?)
    zero = a.loc[a["successes"] == 0, DESIGN_COLUMNS]
    zero = zero.sample(min(len(zero), 200), random_state=0).sort_values("design_id")
    half0 = simulate_ensembles(runner, "robust dt/2 zeros", at(cfg, 2), rc,
                               zero.reset_index(drop=True))
    share0, differ0, n0 = fisher_share(a[a["design_id"].isin(zero["design_id"])], half0)
    both = a.merge(half, on="design_id", suffixes=("", "_half"))
    # the refined designs (refine_runs each at dt) at dt/2 with as many runs: a test with power
    top = a.loc[a["runs"] >= rc.refine_runs, DESIGN_COLUMNS].reset_index(drop=True)
    half_top = simulate_ensembles(runner, "robust dt/2 refined", at(cfg, 2), replace(
        rc, sequential=False, max_runs=rc.refine_runs, chunk_size=5), top)
    share_top, differ_top, n_top = fisher_share(a[a["design_id"].isin(top["design_id"])], half_top)
    pairs = a.merge(half_top, on="design_id", suffixes=("", "_half"))
    quarter = simulate_ensembles(runner, "robust dt/4 refined", at(cfg, 4), replace(
        rc, sequential=False, max_runs=rc.refine_runs, chunk_size=5), top)
    share_q, differ_q, n_q = fisher_share(half_top, quarter)
    pairs = pairs.merge(quarter[["design_id", "p_success"]].rename(columns={"p_success": "p_success_quarter"}),
                        on="design_id")
    return {"refined_compared": n_top, "refined_differ": differ_top, "refined_share": share_top,
            "refined_half_vs_quarter_differ": differ_q, "refined_half_vs_quarter_share": share_q,
            "refined_p": pairs[["design_id", "p_success", "p_success_half", "p_low_half", "p_high_half",
                                "p_success_quarter"]].round(3)
            .to_dict(orient="records"),
            "refined_corr_p": float(np.corrcoef(pairs["p_success"], pairs["p_success_half"])[0, 1])
            if len(pairs) > 2 else None,"compared_with_success": n, "differ": differ, "fisher_share": share,
            "mean_abs_dp": float((both["p_success"] - both["p_success_half"]).abs().mean()) if len(both) else None,
            "corr_p": float(np.corrcoef(both["p_success"], both["p_success_half"])[0, 1]) if len(both) > 2 else None,
            "zeros_compared": n0, "zeros_differ": differ0, "zeros_share": share0,
            "zeros_with_success_at_half": int((half0["successes"] > 0).sum()),
            "robust_dt": len(robust_set(a, rc.p_min)), "robust_dt_half_among_compared": len(robust_set(half, rc.p_min))}


def engines(overrides: list[str]) -> dict:
    out = {}
    sets, means, tables = {}, {}, {}
    for engine in ("pybullet", "mujoco"):
        cfg, runner, outcomes = setup([*overrides, f"sim={engine}"])
        t0 = time.perf_counter()
        a = ensembles(cfg, runner, outcomes, f"robust {engine}")
        r = robust_set(a, cfg.robust.p_min)
        labels = cluster(cfg.cluster, r[DESIGN_COLUMNS])
        stats = table2(r, labels, cfg.cluster.n_report)
        sets[engine] = set(r["design_id"])
        means[engine] = stats
        tables[engine] = a
        top = best_designs(a, 1)
        out[engine] = {"entered": len(a), "runs": int(a["runs"].sum()), "robust": len(r),
                       "best_p": float(a["p_success"].max()) if len(a) else None,
                       "best": top[[*DESIGN_COLUMNS, "runs", "successes", "p_success", "p_low", "p_high"]].to_dict(
                           orient="records"),
                       "nominal_successes": int((outcomes["category"] == "success").sum()),
                       "designs_with_a_success": int((a["successes"] > 0).sum()),
                       "time_simulate_s": runner.timings["simulate"], "time_robust_s": time.perf_counter() - t0,
                       "table2": stats.round(2).to_dict(orient="records")}
    out["jaccard_robust_sets"] = jaccard(sets["pybullet"], sets["mujoco"])
    wins = {e: set(t.loc[t["successes"] > 0, "design_id"]) for e, t in tables.items()}
    out["designs_with_a_success_shared"] = len(wins["pybullet"] & wins["mujoco"])
    out["jaccard_designs_with_a_success"] = jaccard(wins["pybullet"], wins["mujoco"])
    both = tables["pybullet"].merge(tables["mujoco"], on="design_id", suffixes=("_pb", "_mj"))
    out["designs_in_both_ensembles"] = len(both)
    for column in ("height_median", "p_success"):
        pair = both[[f"{column}_pb", f"{column}_mj"]].dropna()
        out[f"corr_{column}"] = float(np.corrcoef(pair.to_numpy().T)[0, 1]) if len(pair) > 2 else None
    # cluster means: matched when within 1.5 mm (the paper's grid step) in every coordinate
    cols = ["x_h_mean", "y_h_mean", "x_k_mean", "y_k_mean"]
    pa, mu = means["pybullet"][cols].to_numpy(), means["mujoco"][cols].to_numpy()
    matched = sum(bool((np.abs(mu - p).max(axis=1) <= 1.5).any()) for p in pa) if len(pa) and len(mu) else 0
    union = len(pa) + len(mu) - matched
    out["jaccard_cluster_means_1.5mm"] = matched / union if union else float("nan")
    return out


if __name__ == "__main__":
    command, rest = sys.argv[1], sys.argv[2:]
    result = {"screen": screen, "seeds": seeds, "dt": dt, "engines": engines}[command](rest)
    print(json.dumps(result, indent=2, default=str))
