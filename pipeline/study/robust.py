"""The robust study: which pulley positions jump over the threshold and land upright *reliably*, and how
precisely the pulleys must be placed (issue 13).

`robust_study` runs after the nominal sweep: it screens the nominal outcomes
(`stages.robust.entering`), simulates the ensembles chunk by chunk in parallel (cached per chunk like
the simulate stage, keyed by this stage's own code version), takes the robust set (Wilson interval
above `robust.p_min`), clusters it (Ward, Table 2), evaluates the paper's cluster means, the tolerance
radius of each robust cluster's representative, writes robust.parquet, robust_table2.csv,
robust_tolerance.csv, plots and recordings, and returns a summary that `robust_section` turns into the
report's "Robust designs" section.
"""

from __future__ import annotations

import functools
import math
import sys
import tempfile
import time
from dataclasses import asdict, replace
from pathlib import Path

import joblib
import numpy as np
import pandas as pd
from scipy.stats import fisher_exact
from tqdm import tqdm

from pipeline.config import DesignConfig, JumpConfig, PipelineConfig, RobustConfig, jump_slice
from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.model.paper import CLUSTER_SDS as PAPER_SDS
from pipeline.sim.jumper import Jumper, settings_line
from pipeline.study.cache import atomic_write, code_version
from pipeline.study.executor import map_chunks
from pipeline.study.replay import write_jump_recording
from pipeline.study.runner import Runner
from pipeline.study.stages import robust as ens
from pipeline.study.stages.cluster import cluster, table2
from pipeline.study.stages.simulate import simulation_key

ROBUST_MODULE = "pipeline.study.stages.robust"
DESIGN_COLUMNS = ["design_id", *PARAMETERS]


def simulation_part(rc: RobustConfig) -> dict:
    """The robust settings the ensemble rows depend on (not the tolerance, plot or recording settings)."""
    data = asdict(rc)
    for key in ("enabled", "chunk_size", "tolerance_rhos", "tolerance_runs", "recordings", "refine", "refine_runs"):
        data.pop(key)
    return data


def simulate_ensembles(runner: Runner, name: str, cfg: JumpConfig, rc: RobustConfig,
                       designs: pd.DataFrame) -> pd.DataFrame:
    """Ensemble rows for `designs`: chunked, parallel (runner's executor), cached per chunk in Parquet."""
    start = time.perf_counter()
    version = code_version(ROBUST_MODULE, str(cfg.sim.engine))
    part_rc = simulation_part(rc)
    size = rc.chunk_size
    parts = [designs.iloc[i:i + size] for i in range(0, len(designs), size)]
    keys = [joblib.hash(("robust", version, simulation_key(cfg), part_rc, p.to_numpy())) for p in parts]
    expected = lambda p: list(p.columns) + ens.columns(rc)  # noqa: E731
    results: list[pd.DataFrame | None] = []
    for key, p in zip(keys, parts, strict=True):
        table = runner.chunks.load(key)
        ok = (table is not None and list(table.columns) == expected(p) and len(table) == len(p)
              and np.array_equal(table[list(p.columns)].to_numpy(), p.to_numpy()))
        results.append(table if ok else None)
    todo = [i for i, r in enumerate(results) if r is None]
    if todo:
        bar = tqdm(total=len(designs), initial=len(designs) - sum(len(parts[i]) for i in todo), unit="design",
                   desc=name, file=sys.stderr, dynamic_ncols=True, mininterval=1.0)

        def on_result(j: int, table: pd.DataFrame) -> None:
            i = todo[j]
            runner.chunks.save(keys[i], table)
            results[i] = runner.chunks.load(keys[i])  # as a re-run sees it: same dtypes
            bar.update(len(table))

        try:
            map_chunks(functools.partial(ens.robust_chunk, rc, cfg), [parts[i] for i in todo], runner.executor,
                       on_result)
        finally:
            bar.close()
    runner.timings[name] = time.perf_counter() - start
    runner.log(f"[{name}] computed {len(todo)} of {len(parts)} chunks, reused {len(parts) - len(todo)} "
               f"({len(designs):,} designs, {runner.timings[name]:.1f} s)")
    if not results:
        return pd.DataFrame(columns=expected(designs))
    return pd.concat(results, ignore_index=True)


BEST = ["p_low", "p_success", "design_id"]  # ranking of designs: highest p_low, then p_success, then lowest id


def best_designs(table: pd.DataFrame, n: int) -> pd.DataFrame:
    return table.sort_values(BEST, ascending=[False, False, True]).head(n)


def refine(runner: Runner, cfg: JumpConfig, rc: RobustConfig, table: pd.DataFrame) -> pd.DataFrame:
    """The table with its `rc.refine` best designs given `rc.refine_runs` runs (members 0..n-1 are the same
    runs as before: results are deterministic), so the designs a report recommends have precise estimates,
    not the few runs that sufficed to decide them (and that selected them: diluted by the many new runs)."""
    if not rc.refine or not len(table):
        return table
    top = best_designs(table[table["successes"] > 0], rc.refine)  # a design without a success stays at p 0
    top = top.loc[top["runs"] < rc.refine_runs, DESIGN_COLUMNS].sort_values("design_id").reset_index(drop=True)
    if not len(top):
        return table
    workers = 2 if runner.executor.n_jobs < 0 else max(1, runner.executor.n_jobs)
    full = simulate_ensembles(runner, "robust refine", cfg, replace(
        rc, sequential=False, max_runs=rc.refine_runs, chunk_size=max(1, -(-len(top) // workers))), top)
    rest = table[~table["design_id"].isin(full["design_id"])]
    return pd.concat([rest, full], ignore_index=True).sort_values("design_id").reset_index(drop=True)


def robust_set(table: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Designs whose interval lies above p_min."""
    return table[table["p_low"] > p_min]


def paper_means_ensemble(cfg: JumpConfig, rc: RobustConfig) -> pd.DataFrame:
    """Every paper cluster mean's own p_success: the full ensemble (max_runs) at each mean."""
    full = RobustConfig(**{**asdict(rc), "sequential": False})
    jumper = Jumper(cfg)
    try:
        designs = [DesignConfig(*m) for m in PAPER_MEANS.values()]
        rows = ens.ensemble(jumper, designs, full)
    finally:
        jumper.close()
    table = pd.DataFrame(rows, columns=ens.columns(rc))
    table.insert(0, "paper_cluster", list(PAPER_MEANS))
    for i, p in enumerate(PARAMETERS):
        table.insert(1 + i, p, [m[i] for m in PAPER_MEANS.values()])
    return table


def tolerance_table(cfg: JumpConfig, rc: RobustConfig, picks: pd.DataFrame) -> pd.DataFrame:
    """p_success per pulley tolerance rho for each picked design (columns design_id, label, x_h..y_k)."""
    jumper = Jumper(cfg)
    rows = []
    try:
        for pick in picks.itertuples(index=False):
            design = DesignConfig(*(float(getattr(pick, p)) for p in PARAMETERS))
            curve = ens.tolerance_curve(jumper, design, rc)
            for key in ("label", *reversed(DESIGN_COLUMNS)):
                curve.insert(0, key, getattr(pick, key))
            rows.append(curve)
    finally:
        jumper.close()
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def radii(tolerance: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Per design of a tolerance table: the certified and the estimated tolerance radius [mm]."""
    rows = []
    for (design_id, label), curve in tolerance.groupby(["design_id", "label"], sort=False):
        certified, estimated = ens.tolerance_radius(curve.sort_values("rho"), p_min)
        rows.append({"design_id": design_id, "label": label, "radius_certified": certified,
                     "radius_estimated": estimated})
    return pd.DataFrame(rows, columns=["design_id", "label", "radius_certified", "radius_estimated"])


def representatives(table: pd.DataFrame, robust: pd.DataFrame, labels: pd.DataFrame, n: int) -> pd.DataFrame:
    """One design per robust cluster (highest p_low, then p_success, then design_id); with no robust design,
    the n designs of highest p_low instead (label "best_k")."""
    if len(robust):
        data = robust.merge(labels, on="design_id")
        picks = [best_designs(g, 1).iloc[0].assign(label=f"robust_cluster_{c}")
                 for c, g in data.groupby("cluster") if c <= n]
        return pd.DataFrame(picks)[DESIGN_COLUMNS + ["label"]].reset_index(drop=True)
    best = best_designs(table, n)
    return best.assign(label=[f"best_{i + 1}" for i in range(len(best))])[DESIGN_COLUMNS + ["label"]]


def record_members(cfg: JumpConfig, rc: RobustConfig, pick: pd.Series, threshold: float
                   ) -> tuple[pd.DataFrame, dict[str, bytes]]:
    """Recordings of the first `rc.recordings` ensemble members of one design (one file per member: the
    same design, its own pulleys, tension, friction and wire ends), to see why some land and some fall."""
    jumper = Jumper(cfg)
    design = DesignConfig(*(float(pick[p]) for p in PARAMETERS))
    u = ens.sobol(rc, max(rc.recordings, 1))[:rc.recordings]
    specs = [ens.member_spec(jumper.spec, design, row, rc) for row in u]
    entries, files = [], {}
    try:
        results = jumper.run_specs(specs, record=True)
        with tempfile.TemporaryDirectory() as tmp:
            for j, (spec, (outcome, traj)) in enumerate(zip(specs, results, strict=True)):
                if traj is None or not traj.t:
                    continue
                name = (f"replay/robust_{pick['label']}_design_{int(pick['design_id'])}_member_{j}_"
                        f"{outcome.category}.rrd")
                path = Path(tmp) / name
                path.parent.mkdir(parents=True, exist_ok=True)
                write_jump_recording(path, spec.robot, spec.wire(), traj, outcome, design,
                                     settings_line(spec) + f" (ensemble member {j})", threshold)
                files[name] = path.read_bytes()
                entries.append({"design_id": int(pick["design_id"]), "member": j, "category": outcome.category,
                                "height": outcome.height, "tension": spec.tension,
                                "friction": spec.physics.friction, "recording": name})
    finally:
        jumper.close()
    return pd.DataFrame(entries), files


def _write(out: Path, name: str, table: pd.DataFrame, csv: bool = True) -> None:
    atomic_write(out / f"{name}.parquet", lambda tmp: table.to_parquet(tmp, index=False, compression="zstd"))
    if csv:
        atomic_write(out / f"{name}.csv", lambda tmp: table.to_csv(tmp, index=False))


def distances_to_paper(stats: pd.DataFrame) -> pd.DataFrame:
    """Each paper cluster mean's distance to the nearest robust cluster mean, in units of the paper's SDs
    (sqrt of the sum over the four coordinates of (difference / paper SD)^2)."""
    rows = []
    for k, mean in PAPER_MEANS.items():
        sd = np.array(PAPER_SDS[k])
        best, which = math.inf, None
        for row in stats.itertuples(index=False):
            ours = np.array([getattr(row, f"{p}_mean") for p in PARAMETERS])
            d = float(np.sqrt((((ours - np.array(mean)) / sd) ** 2).sum()))
            if d < best:
                best, which = d, int(row.cluster)
        rows.append({"paper_cluster": k, "nearest_robust_cluster": which, "distance_sd": best})
    return pd.DataFrame(rows)


def dt_comparison(table: pd.DataFrame, rc: RobustConfig, dt: float) -> pd.DataFrame:
    """How p moves with dt, from the ensemble's own runs: per dt level, the runs and successes over all
    designs and over the refined ones (rc.refine_runs runs each), and how many refined designs' p at
    that level differs from the first level's (two-sided Fisher exact test at 5 %)."""
    factors = ens.dt_factors(rc)
    if len(factors) < 2 or not len(table):
        return pd.DataFrame()
    refined = table[table["runs"] >= rc.refine_runs]
    first = factors[0]
    rows = []
    for f in factors:
        differ = sum(
            fisher_exact([[r[f"successes_dt{f}"], r[f"runs_dt{f}"] - r[f"successes_dt{f}"]],
                          [r[f"successes_dt{first}"], r[f"runs_dt{first}"] - r[f"successes_dt{first}"]]]).pvalue < 0.05
            for _, r in refined.iterrows()) if f != first else 0
        k, n = int(table[f"successes_dt{f}"].sum()), int(table[f"runs_dt{f}"].sum())
        kr, nr = int(refined[f"successes_dt{f}"].sum()), int(refined[f"runs_dt{f}"].sum())
        rows.append({"dt_ms": dt / f * 1e3, "factor": f, "runs": n, "successes": k, "p_all": k / n if n else math.nan,
                     "refined_runs": nr, "refined_successes": kr, "p_refined": kr / nr if nr else math.nan,
                     "refined_differ_from_first": differ, "refined": len(refined)})
    return pd.DataFrame(rows)


def robust_study(runner: Runner, cfg: PipelineConfig, outcomes: pd.DataFrame, out: Path, log=print) -> dict:
    """The whole robust stage (see the module docstring); returns the summary `robust_section` reads."""
    from pipeline.study import robust_plots  # matplotlib only when the stage runs

    rc = cfg.robust
    threshold = cfg.outcome.height_threshold
    jcfg = jump_slice(cfg)
    enter = ens.entering(outcomes, threshold, rc)
    designs = outcomes.loc[enter, DESIGN_COLUMNS].reset_index(drop=True)
    log(f"[robust] {len(designs):,} of {len(outcomes):,} designs enter the ensemble "
        f"(screened out: nominal {', '.join(ens.SKIP)}, or height outside {threshold - rc.screen_below:g}-"
        f"{threshold + rc.screen_above:g} mm)")
    table = simulate_ensembles(runner, "robust", jcfg, rc, designs)
    table = refine(runner, jcfg, rc, table)
    table = table.merge(outcomes[["design_id", "category", "height"]].rename(
        columns={"category": "nominal_category", "height": "nominal_height"}), on="design_id", how="left")
    robust = robust_set(table, rc.p_min)
    log(f"[robust] {len(robust):,} robust designs (95 % interval above p_min {rc.p_min:g}); "
        f"{int(table['runs'].sum()):,} runs")
    labels = runner.stage("robust cluster", cluster, cfg.cluster, robust[DESIGN_COLUMNS])
    stats = table2(robust, labels, cfg.cluster.n_report)
    paper = runner.stage("robust paper means", paper_means_ensemble, jcfg, rc)
    picks = representatives(table, robust, labels, cfg.cluster.n_report)
    tolerance = runner.stage("robust tolerance", tolerance_table, jcfg, rc, picks) if len(picks) else pd.DataFrame()
    rad = radii(tolerance, rc.p_min) if len(tolerance) else pd.DataFrame()
    recordings = pd.DataFrame()
    if cfg.replay.enabled and rc.recordings > 0 and len(picks):
        recordings, files = runner.stage("robust recordings", record_members, jcfg, rc, picks.iloc[0], threshold)
        for name, data in files.items():
            atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
    _write(out, "robust", table.merge(labels, on="design_id", how="left"), csv=False)
    _write(out, "robust_table2", stats)
    _write(out, "robust_paper_means", paper)
    _write(out, "robust_tolerance", tolerance)
    bounds = {p: list(getattr(cfg.grid, p)) for p in PARAMETERS}
    robust_plots.p_success_map(out / "robust_p_success.png", table, outcomes, bounds, rc.p_min)
    if len(tolerance):
        robust_plots.tolerance_plot(out / "robust_tolerance.png", tolerance, rc.p_min)
    robust_plots.write_robust_overview(out / "robust_overview.rrd", table, PAPER_MEANS)
    best = best_designs(table, 5)
    simulate_time = runner.timings.get("simulate", math.nan)
    return {
        "p_min": rc.p_min, "seed": rc.seed, "dt": cfg.sim.dt, "entered": len(designs), "designs": len(outcomes),
        "runs": int(table["runs"].sum()), "robust": len(robust), "robust_ids": robust["design_id"].tolist(),
        "table2": stats, "labels": labels, "paper": paper, "best": best, "radii": rad, "tolerance": tolerance,
        "distances": distances_to_paper(stats) if len(stats) else pd.DataFrame(),
        "recordings": recordings, "ranges": rc, "dt_levels": dt_comparison(table, rc, cfg.sim.dt),
        "nominal_successes": int((outcomes["category"] == "success").sum()),
        "nominal_successes_robust": int(robust["nominal_category"].eq("success").sum()),
        "any_success": int((table["successes"] > 0).sum()),
        "time_robust_s": runner.timings.get("robust", math.nan) + runner.timings.get("robust refine", 0.0),
        "time_simulate_s": simulate_time,
        "failures": table[[f"n_{c}" for c in ens.COUNTED] + ["n_other"]].sum().to_dict() if len(table) else {},
    }


def _md(table: pd.DataFrame, floatfmt: str = ".2f") -> str:
    if not len(table):
        return "(none)"
    head = "| " + " | ".join(map(str, table.columns)) + " |"
    rule = "|" + "---|" * len(table.columns)

    def cell(v: object) -> str:
        return format(v, floatfmt) if isinstance(v, float) else str(v)
    body = ("| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False))
    return "\n".join([head, rule, *body])


def _dt_text(s: dict) -> str:
    """The timestep's part of the ensemble, and how p moves with it (from the same runs)."""
    rc: RobustConfig = s["ranges"]
    factors = ens.dt_factors(rc)
    if len(factors) == 1:
        return (f"The timestep is not a factor (`robust.dt_factors` = {factors}): p_success is conditional on "
                f"dt = {s['dt'] / factors[0] * 1e3:g} ms, and on the coarse grid in MuJoCo the best designs' p differs "
                "significantly at dt/2 (docs/robust.md).")
    levels = s["dt_levels"]
    text = ("The timestep is a factor too: each run at one of dt = "
            + ", ".join(f"{s['dt'] / f * 1e3:g}" for f in factors)
            + " ms, balanced (one more Sobol dimension), because p at dt and dt/2 differs by more than sampling "
            "noise (docs/robust.md); p_success is the average over these timesteps.")
    if len(levels):
        refined = int(levels.iloc[0]["refined"])

        def level(r) -> str:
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


def robust_section(s: dict, threshold: float) -> str:
    """The report's "Robust designs" section, leading with the answer."""
    rc: RobustConfig = s["ranges"]
    best = s["best"]
    lines = ["## Robust designs", ""]
    if s["robust"]:
        top = best.iloc[0]
        lines.append(f"**Answer: {s['robust']} design(s) jump over {threshold:g} mm and land upright with probability "
                     f"above {rc.p_min:g} (95 % Wilson interval above it)**; the most reliable is design "
                     f"{int(top['design_id'])} (x_h, y_h, x_k, y_k = {top['x_h']:g}, {top['y_h']:g}, {top['x_k']:g}, "
                     f"{top['y_k']:g} mm): {int(top['successes'])}/{int(top['runs'])} runs succeed, "
                     f"p in [{top['p_low']:.2f}, {top['p_high']:.2f}].")
    else:
        top = best.iloc[0] if len(best) else None
        where = ("" if top is None else
                 f" The highest p_success is {top['p_success']:.2f} ({int(top['successes'])}/{int(top['runs'])} runs, "
                 f"95 % interval [{top['p_low']:.2f}, {top['p_high']:.2f}]) at design {int(top['design_id'])} "
                 f"(x_h, y_h, x_k, y_k = {top['x_h']:g}, {top['y_h']:g}, {top['x_k']:g}, {top['y_k']:g} mm).")
        lines.append(f"**Answer: no design is robust**: none jumps over {threshold:g} mm and lands upright with a "
                     f"probability certainly above {rc.p_min:g} under the tolerances below.{where}")
    f = s["failures"]
    lines += ["", f"{s['entered']:,} of {s['designs']:,} designs entered the ensemble, {s['runs']:,} runs in all "
              f"(robust stage {s['time_robust_s']:.1f} s vs nominal simulate {s['time_simulate_s']:.1f} s). "
              f"{s['any_success']:,} designs succeeded at least once; of the {s['nominal_successes']} nominal "
              "successes "
              f"{s['nominal_successes_robust']} are robust. Failed runs: "
              + ", ".join(f"{k[2:]} {int(v):,}" for k, v in f.items()) + ".", "",
              "Each run is a full simulation with its own parameters (scrambled Sobol, seed "
              f"{rc.seed}): pulleys +-{rc.pulley_tol:g} mm per coordinate, tension +-{100 * rc.tension_rel:g} %, "
              f"ground friction {rc.friction[0]:g}-{rc.friction[1]:g}, wire ends P0a/P3a +-{rc.wire_end_tol:g} mm per "
              f"coordinate (all OUR CHOICE, conf/robust/default.yaml). {_dt_text(s)} Runs per design: "
              f"{rc.first_runs}, then +{rc.round_runs} while the interval straddles p_min, up to {rc.max_runs}; "
              f"the {rc.refine} designs of highest p_low then get {rc.refine_runs}.", "",
              "Most reliable designs (robust.parquet has all):", "",
              _md(best[DESIGN_COLUMNS + ["runs", "successes", "p_success", "p_low", "p_high", "height_median",
                                         "height_p05", "height_p95", "margin_median", "n_too_low", "n_fell"]
                   + [c for c in best.columns if c.startswith(("runs_dt", "successes_dt"))]]), "",
              "Landing margin: the smallest clearance [mm] of trunk, actuator, thigh and shank above the ground from "
              "touch-down to the end of the run (<= contact distance: a fall).", "",
              "### Robust Table 2", "", _md(s["table2"]), "",
              "### The paper's cluster means under the same ensemble", "",
              _md(s["paper"][["paper_cluster", *PARAMETERS, "runs", "successes", "p_success", "p_low", "p_high",
                              "height_median", "n_too_low", "n_fell"]])]
    if len(s["distances"]):
        lines += ["", "Distance of each paper mean to the nearest robust cluster mean, in paper SDs:", "",
                  _md(s["distances"])]
    if len(s["radii"]):
        lines += ["", "### Tolerance radius", "",
                  f"The largest pulley tolerance rho (+-rho mm per coordinate, other factors as above) at which "
                  f"p_success stays above {rc.p_min:g}: certified = 95 % lower bound above it, estimated = point "
                  f"estimate; rho tried: {', '.join(f'{r:g}' for r in rc.tolerance_rhos)} mm, {rc.tolerance_runs} "
                  "runs each (common random numbers); NaN: even exact pulleys (rho 0) do not reach it.", "",
                  _md(s["radii"]), "", _md(s["tolerance"][["design_id", "label", "rho", "runs", "successes",
                                                          "p_success", "p_low", "p_high"]]),
                  "", "![tolerance](robust_tolerance.png)"]
    lines += ["", "![p_success](robust_p_success.png)", ""]
    if len(s["recordings"]):
        lines += ["Recordings of ensemble members of the first design above: "
                  + ", ".join(f"[{r.category}]({r.recording})" for r in s["recordings"].itertuples(index=False)), ""]
    return "\n".join(lines)
