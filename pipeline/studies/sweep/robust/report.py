"""The robust stage written out: the report's "Robust designs" section (the answer first, then how the runs
fail, how p moves with dt, the most reliable designs, the robust Table 2, the paper's cluster means,
tolerance radii and recordings), its tables, figures and recordings, and summary.json's block."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from pipeline.config import PipelineConfig
from pipeline.ensembles.ensemble import COUNTED
from pipeline.ensembles.factors import describe, dt_factors
from pipeline.ensembles.ranking import best_designs, robust_set
from pipeline.model.design import DESIGN_COLUMNS, PARAMETERS
from pipeline.outputs.declared import Output
from pipeline.outputs.markdown import markdown_table
from pipeline.sim.outcome import SUCCESS
from pipeline.studies.sweep.robust.results import RobustResults
from pipeline.studies.sweep.robust.select import stage_time

BEST_COLUMNS = [*DESIGN_COLUMNS, "runs", "successes", "p_success", "p_low", "p_high", "height_median", "height_p05",
                "height_p95", "margin_median", "n_too_low", "n_fell"]
LEVEL_COLUMNS = ("runs_dt", "successes_dt")  # prefixes of the per-dt-level columns


def _dt_text(r: RobustResults, dt: float) -> str:
    """The timestep's part of the ensemble, and how p moves with it (from the same runs)."""
    factors = dt_factors(r.rc)
    if len(factors) == 1:
        return (f"The timestep is not a factor (`robust.dt_factors` = {factors}): p_success is conditional on "
                f"dt = {dt / factors[0] * 1e3:g} ms, and on the coarse grid in MuJoCo the best designs' p differs "
                "significantly at dt/2 (docs/robust.md).")
    levels = r.dt_levels
    text = ("The timestep is a factor too: each run at one of dt = "
            + ", ".join(f"{dt / f * 1e3:g}" for f in factors)
            + " ms, balanced (one more Sobol dimension), because p at dt and dt/2 differs by more than sampling "
            "noise (docs/robust.md); p_success is the average over these timesteps.")
    if len(levels):
        refined = int(levels.iloc[0]["refined"])

        def level(r: Any) -> str:
            part = f"dt {r.dt_ms:g} ms: {r.successes:,} of {r.runs:,} runs succeed (p {r.p_all:.3f})"
            return part + (f", in the {refined} refined designs {r.refined_successes:,} of {r.refined_runs:,} "
                           f"(p {r.p_refined:.2f})" if refined else "")
        text += (" **How p moves with dt (the same runs split by level):** "
                 + "; ".join(level(r) for r in levels.itertuples(index=False)) + ".")
        if refined:
            differ = "; ".join(f"{int(r.refined_differ_from_first)} at dt {r.dt_ms:g} ms"
                               for r in levels.iloc[1:].itertuples(index=False))
            text += (f" Refined designs whose p differs from their p at dt {levels.iloc[0]['dt_ms']:g} ms "
                     f"(Fisher, 5 %): {differ} of {refined}.")
    return text


def robust_answer(r: RobustResults, threshold: float, tolerances: str = "the tolerances below") -> str:
    """Whether any design is robust, and the most reliable design with its interval: the section's answer
    and the report's verdict."""
    rc = r.rc
    best, robust = best_designs(r.table, 1), robust_set(r.table, rc.p_min)
    top = best.iloc[0] if len(best) else None
    where = ("" if top is None else
             f"design {int(top['design_id'])} (x_h, y_h, x_k, y_k = {top['x_h']:g}, {top['y_h']:g}, {top['x_k']:g}, "
             f"{top['y_k']:g} mm): p_success {top['p_success']:.2f}, {int(top['successes'])}/{int(top['runs'])} runs, "
             f"95 % interval [{top['p_low']:.2f}, {top['p_high']:.2f}]")
    if len(robust):
        return (f"**{len(robust)} design{'s' if len(robust) != 1 else ''} jump over {threshold:g} mm and land upright "
                f"with probability above {rc.p_min:g}** (95 % Wilson interval above it) under {tolerances}; the most "
                f"reliable is {where}.")
    if top is None:
        tail = " No design entered the ensemble."
    elif top["successes"] == 0:  # p 0 everywhere: no design to call the most reliable
        tail = (f" No design succeeded in any of its runs ({len(r.table):,} designs, "
                f"{int(r.table['runs'].sum()):,} runs).")
    else:
        tail = f" The most reliable is {where}."
    return (f"**No design is robust**: none jumps over {threshold:g} mm and lands upright with a probability "
            f"certainly above {rc.p_min:g} under {tolerances}." + tail)


def _tolerance_text(r: RobustResults, p_min: float) -> list[str]:
    """The tolerance radii and p per rho, with the designs that never succeed at any rho (all the rows of a
    small grid) folded into one line instead of a table of zeros."""
    tol, rc = r.tolerance, r.rc
    never = tol.groupby("design_id")["successes"].transform("sum").eq(0)
    rhos = ", ".join(f"{rho:g}" for rho in rc.tolerance_rhos)
    lines = []
    if r.radii[["radius_certified", "radius_estimated"]].isna().all().all():
        lines.append(f"No design keeps p_success above {p_min:g} at any rho, not even with exact pulleys (rho 0): "
                     f"no tolerance radius for the {len(r.radii)} designs tried.")
    else:
        lines.append(markdown_table(r.radii))
    if never.any():
        folded = tol[never].drop_duplicates("design_id")
        names = ", ".join(f"{int(d)} ({label})" for d, label in zip(folded["design_id"], folded["label"], strict=True))
        lines += ["", f"Design{'s' if len(folded) != 1 else ''} {names}: no success in any run at any rho ({rhos} mm, "
                      f"{int(tol[never]['runs'].max())} runs each; 95 % upper bound "
                      f"{tol[never]['p_high'].max():.2f})."]
    if (~never).any():
        lines += ["", markdown_table(tol.loc[~never, ["design_id", "label", "rho", "runs", "successes", "p_success",
                                                      "p_low", "p_high"]]), "",
                  f"Each row is {int(tol['runs'].max())} runs, [p_low, p_high] its {rc.confidence:.0%} Wilson "
                  "interval: a p that rises or falls with rho by less than the intervals' overlap is sampling noise, "
                  "not an effect of the pulleys."]
    return lines


def robust_section(r: RobustResults, outcomes: pd.DataFrame, cfg: PipelineConfig, timings: dict[str, float],
                   written: Sequence[Output]) -> str:
    """The report's "Robust designs" section, leading with the answer; `written`: its declared files."""
    shown = {o.name: o for o in written}
    rc, table, threshold = r.rc, r.table, cfg.outcome.height_threshold
    best = best_designs(table, 5)
    robust = robust_set(table, rc.p_min)
    lines = ["## Robust designs", "", "Answer: " + robust_answer(r, threshold)]
    f = table[[f"n_{c}" for c in COUNTED] + ["n_other"]].sum().to_dict() if len(table) else {}
    cost, simulate = stage_time(timings), timings.get("simulate", math.nan)
    lines += ["", f"{r.entered:,} of {len(outcomes):,} designs entered the ensemble, {int(table['runs'].sum()):,} runs "
              f"in all (in this run the robust stage took {cost:.1f} s, the nominal simulate stage {simulate:.1f} s: "
              f"{cost / simulate:.2f}x, the stage's cost only if neither was reused from the cache). "
              f"{int((table['successes'] > 0).sum()):,} designs succeeded at least once; of the "
              f"{int((outcomes['category'] == SUCCESS).sum())} nominal successes "
              f"{int(robust['nominal_category'].eq(SUCCESS).sum())} are robust. Failed runs: "
              + ", ".join(f"{k[2:]} {int(v):,}" for k, v in f.items()) + ".", "",
              "Each run is a full simulation with its own parameters (scrambled Sobol, seed "
              f"{rc.seed}): {describe(rc)} (all OUR CHOICE, conf/robust/default.yaml). {_dt_text(r, cfg.sim.dt)} "
              "Runs per design: "
              f"{rc.first_runs}, then +{rc.round_runs} while the interval straddles p_min, up to {rc.max_runs}; "
              f"the {rc.refine} designs of highest p_low then get {rc.refine_runs}"
              + (f", again for up to {rc.refine_rounds} rounds while unrefined designs rise among the best "
                 f"({int((r.table['runs'] >= rc.refine_runs).sum())} designs refined)" if rc.refine_rounds > 1 else "")
              + ".", "",
              "Most reliable designs (robust.parquet has all):", "",
              markdown_table(best[BEST_COLUMNS + [c for c in best.columns if c.startswith(LEVEL_COLUMNS)]]), "",
              "Landing margin: the smallest clearance [mm] of trunk, actuator, thigh and shank above the ground from "
              "touch-down to the end of the run (<= contact distance: a fall).", "",
              "### Robust Table 2", "", markdown_table(r.table2), "",
              "### The paper's cluster means under the same ensemble", "",
              markdown_table(r.paper[["paper_cluster", *PARAMETERS, "runs", "successes", "p_success", "p_low", "p_high",
                              "height_median", "n_too_low", "n_fell"]])]
    if len(r.distances):
        lines += ["", "Distance of each paper mean, in paper SDs, to the nearest robust cluster mean (none without a "
                  f"robust design) and to the nearest of the {rc.refine} recommended designs (highest p_low):", "",
                  markdown_table(r.distances)]
    if len(r.radii):
        lines += ["", "### Tolerance radius", "",
                  f"The largest pulley tolerance rho (+-rho mm per coordinate, other factors as above) at which "
                  f"p_success stays above {rc.p_min:g}: certified = 95 % lower bound above it, estimated = point "
                  f"estimate; rho tried: {', '.join(f'{rho:g}' for rho in rc.tolerance_rhos)} mm, {rc.tolerance_runs} "
                  "runs each (common random numbers); NaN: even exact pulleys (rho 0) do not reach it.", "",
                  *_tolerance_text(r, rc.p_min),
                  *(["", shown["robust_tolerance.png"].image()] if "robust_tolerance.png" in shown else [])]
    lines += ["", *([shown["robust_p_success.png"].image()] if "robust_p_success.png" in shown else []), "",
              f"Files: {', '.join(o.cited() for o in written)}.", ""]
    if len(r.recordings):
        members = r.recordings
        lines += [f"[{members['recording'].iloc[0]}]({members['recording'].iloc[0]}): {len(members)} ensemble members "
                  f"of design {int(members['design_id'].iloc[0])} side by side, each coloured by its outcome "
                  "(green success, orange fell, blue too low), its parameters on hover and in the members panel:", "",
                  markdown_table(members.drop(columns=["design_id", "recording"])), ""]
    return "\n".join(lines)


def robust_summary(r: RobustResults, timings: dict[str, float]) -> dict:
    """summary.json's robust block."""
    return {"entered": r.entered, "runs": int(r.table["runs"].sum()), "robust": len(robust_set(r.table, r.rc.p_min)),
            "p_min": r.rc.p_min, "seed": r.rc.seed, "dt_factors": list(r.rc.dt_factors),
            "time_robust_s": stage_time(timings)}
