"""The robust study: which pulley positions jump over the threshold and land upright *reliably*, and how
precisely the pulleys must be placed (issue 13).

`stages(cfg)` declares it as stages of the study's DAG, after the nominal sweep (`pipeline.study.dag`):
screen the nominal outcomes (`stages.robust.entering`), simulate the ensembles (a `ChunkJob` of the
generic runner: parallel, cached per chunk, crash retries, progress and resume like the simulate stage),
refine the best designs, take the robust set (Wilson interval above `robust.p_min`), cluster it (Ward,
Table 2), evaluate the paper's cluster means, the tolerance radius of each robust cluster's
representative (or of the best designs) and record ensemble members side by side. `results` gathers them
into the `RobustResults` of the study; `write_outputs` writes robust.parquet, robust_table2.csv,
robust_tolerance.csv, plots and recordings; `pipeline.study.robust_report` writes the report's section.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import fisher_exact

from pipeline.config import ClusterConfig, DesignConfig, JumpConfig, PipelineConfig, RobustConfig
from pipeline.model.design import PARAMETERS
from pipeline.model.paper import CLUSTER_MEANS as PAPER_MEANS
from pipeline.model.paper import CLUSTER_SDS as PAPER_SDS
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.rules import landing_margin
from pipeline.study.cache import atomic_write
from pipeline.study.ensemble_replay import Member, members_table, write_members_recording
from pipeline.study.executor import worker_count
from pipeline.study.results import RobustResults
from pipeline.study.runner import ChunkJob, Runner, Stage
from pipeline.study.stages import robust as ens
from pipeline.study.stages.cluster import cluster, table2

DESIGN_COLUMNS = ["design_id", *PARAMETERS]


def simulate_ensembles(runner: Runner, name: str, cfg: JumpConfig, rc: RobustConfig,
                       designs: pd.DataFrame) -> pd.DataFrame:
    """Ensemble rows for `designs` through the runner (chunks of rc.chunk_size designs)."""
    return runner.map(name, ens.ensemble_job(cfg, rc), designs, rc.chunk_size)


BEST = ["p_low", "p_success", "design_id"]  # ranking of designs: highest p_low, then p_success, then lowest id


def best_designs(table: pd.DataFrame, n: int) -> pd.DataFrame:
    return table.sort_values(BEST, ascending=[False, False, True]).head(n)


def refine_config(rc: RobustConfig, designs: int, workers: int) -> RobustConfig:
    """The refine step's settings: every refined design gets refine_runs runs, the few designs spread
    over the workers."""
    return replace(rc, sequential=False, max_runs=rc.refine_runs, chunk_size=max(1, -(-designs // workers)))


def to_refine(table: pd.DataFrame, rc: RobustConfig) -> pd.DataFrame:
    """The `rc.refine` best designs with a success (a design without one stays at p 0) that hold fewer than
    `rc.refine_runs` runs, by design_id."""
    if not rc.refine or not len(table):
        return table.iloc[:0][DESIGN_COLUMNS]
    top = best_designs(table[table["successes"] > 0], rc.refine)
    return top.loc[top["runs"] < rc.refine_runs, DESIGN_COLUMNS].sort_values("design_id").reset_index(drop=True)


def with_refined(table: pd.DataFrame, refined: pd.DataFrame) -> pd.DataFrame:
    """The table with the refined designs' rows in place of their first ones (members 0..n-1 are the same
    runs as before: results are deterministic), so the designs a report recommends have precise
    estimates, not the few runs that sufficed to decide them (and that selected them)."""
    if not len(refined):
        return table
    rest = table[~table["design_id"].isin(refined["design_id"])]
    return pd.concat([rest, refined], ignore_index=True).sort_values("design_id").reset_index(drop=True)


def refine(runner: Runner, cfg: JumpConfig, rc: RobustConfig, table: pd.DataFrame) -> pd.DataFrame:
    """`with_refined` of the table and its refined designs' full ensembles, `rc.refine_rounds` rounds
    (benchmarks use it; the study runs the same rounds as declared stages)."""
    for name in refine_stage_names(rc):
        top = to_refine(table, rc)
        if not len(top):
            break
        table = with_refined(table, simulate_ensembles(runner, name, cfg,
                                                       refine_config(rc, len(top), worker_count(runner.executor)), top))
    return table


def refine_stage_names(rc: RobustConfig) -> list[str]:
    """Round 1 keeps the stage's old name (and cache); later rounds refine the designs that the refined
    estimates let rise into the best (those estimates fall back from the few runs that selected them)."""
    return ["robust refine", *(f"robust refine {r}" for r in range(2, rc.refine_rounds + 1))]


def robust_set(table: pd.DataFrame, p_min: float) -> pd.DataFrame:
    """Designs whose interval lies above p_min."""
    return table[table["p_low"] > p_min]


def paper_means_ensemble(cfg: JumpConfig, rc: RobustConfig) -> pd.DataFrame:
    """Every paper cluster mean's own p_success: the full ensemble (max_runs) at each mean."""
    full = RobustConfig(**{**asdict(rc), "sequential": False})  # max_runs at each mean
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
    if not len(picks):
        return pd.DataFrame()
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
    for (design_id, label), curve in (tolerance.groupby(["design_id", "label"], sort=False) if len(tolerance)
                                      else []):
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


def record_members(cfg: JumpConfig, rc: RobustConfig, picks: pd.DataFrame, threshold: float
                   ) -> tuple[pd.DataFrame, dict[str, bytes]]:
    """One side-by-side recording (`pipeline.study.ensemble_replay`) of `rc.recordings` ensemble members of
    the first picked design: of its first 4 x recordings members, a mix of every outcome (`pick_members`),
    so a user sees why some land and some fall."""
    if not len(picks) or rc.recordings <= 0:
        return pd.DataFrame(), {}
    pick = picks.iloc[0]
    design = DesignConfig(*(float(pick[p]) for p in PARAMETERS))
    jumper = Jumper(cfg)
    u = ens.sobol(rc, 4 * rc.recordings)
    specs = [ens.member_spec(jumper.spec, design, row, rc) for row in u]
    margins = np.full(len(specs), np.nan)

    def observe(i: int, run: Any, log: Any, stop: Any) -> None:
        margins[i] = landing_margin(run.spec.robot, log, stop)

    try:
        results = jumper.run_specs(specs, record=True, observe=observe)
    finally:
        jumper.close()
    usable = [j for j, (_, traj) in enumerate(results) if traj is not None and traj.t]
    chosen = [usable[k] for k in pick_members([results[j][0].category for j in usable], rc.recordings)]
    members = [Member(j, specs[j], results[j][0], results[j][1], float(margins[j])) for j in chosen]
    if not members:
        return pd.DataFrame(), {}
    name = f"replay/robust_{pick['label']}_design_{int(pick['design_id'])}_members.rrd"
    with tempfile.TemporaryDirectory() as tmp:
        path = write_members_recording(Path(tmp) / "members.rrd", members, design, jumper.spec.with_design(design),
                                       f"{pick['label']} (design {int(pick['design_id'])})", threshold)
        data = path.read_bytes()
    return members_table(members, design, jumper.spec, int(pick["design_id"]), name), {name: data}


def _write(out: Path, name: str, table: pd.DataFrame, csv: bool = True) -> None:
    atomic_write(out / f"{name}.parquet", lambda tmp: table.to_parquet(tmp, index=False, compression="zstd"))
    if csv:
        atomic_write(out / f"{name}.csv", lambda tmp: table.to_csv(tmp, index=False))


def _nearest(mean: np.ndarray, sd: np.ndarray, points: np.ndarray) -> tuple[int | None, float]:
    """Index of the nearest point to `mean` and its distance in units of the paper's SDs (sqrt of the sum
    over the four coordinates of (difference / SD)^2); (None, NaN) without points."""
    if not len(points):
        return None, math.nan
    d = np.sqrt((((points - mean) / sd) ** 2).sum(axis=1))
    i = int(np.argmin(d))
    return i, float(d[i])


def distances_to_paper(stats: pd.DataFrame, table: pd.DataFrame, n_best: int) -> pd.DataFrame:
    """Each paper cluster mean's distance, in paper SDs, to the nearest robust cluster mean and to the
    nearest of the `n_best` designs the report recommends (highest p_low with a success): the second
    still says how far the paper's clusters lie from our best region when no design is robust."""
    best = best_designs(table[table["successes"] > 0], n_best)
    ours = stats[[f"{p}_mean" for p in PARAMETERS]].to_numpy() if len(stats) else np.empty((0, 4))
    rows = []
    for k, mean in PAPER_MEANS.items():
        m, sd = np.array(mean), np.array(PAPER_SDS[k])
        c, d_cluster = _nearest(m, sd, ours)
        b, d_best = _nearest(m, sd, best[list(PARAMETERS)].to_numpy())
        rows.append({"paper_cluster": k,
                     "nearest_robust_cluster": None if c is None else int(stats.iloc[c]["cluster"]),
                     "distance_sd": d_cluster,
                     "nearest_best_design": None if b is None else int(best.iloc[b]["design_id"]),
                     "best_p_success": math.nan if b is None else float(best.iloc[b]["p_success"]),
                     "distance_sd_best": d_best})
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


def entering_designs(outcomes: pd.DataFrame, threshold: float, rc: RobustConfig) -> pd.DataFrame:
    """The designs (design_id and coordinates) that enter the ensemble (`stages.robust.entering`)."""
    return outcomes.loc[ens.entering(outcomes, threshold, rc), DESIGN_COLUMNS].reset_index(drop=True)


def _ensembles(jump: JumpConfig, rc: RobustConfig, designs: pd.DataFrame) -> tuple[ChunkJob, pd.DataFrame, int]:
    return ens.ensemble_job(jump, rc), designs, rc.chunk_size


def _refined_so_far(table: pd.DataFrame, rounds: tuple[pd.DataFrame, ...]) -> pd.DataFrame:
    for refined in rounds:
        table = with_refined(table, refined)
    return table


def _refine(jump: JumpConfig, rc: RobustConfig, n_workers: int, table: pd.DataFrame, *rounds: pd.DataFrame
            ) -> tuple[ChunkJob, pd.DataFrame, int]:
    """One refine round: the best designs not yet refined, given the earlier rounds' refined rows."""
    top = to_refine(_refined_so_far(table, rounds), rc)
    full = refine_config(rc, len(top), n_workers)
    return ens.ensemble_job(jump, full), top, full.chunk_size


def with_nominal(outcomes: pd.DataFrame, table: pd.DataFrame, *rounds: pd.DataFrame) -> pd.DataFrame:
    """The ensemble table with every round's refined rows, the nominal category and height of each design."""
    return _refined_so_far(table, rounds).merge(outcomes[["design_id", "category", "height"]].rename(
        columns={"category": "nominal_category", "height": "nominal_height"}), on="design_id", how="left")


def robust_labels(cluster_cfg: ClusterConfig, rc: RobustConfig, table: pd.DataFrame) -> pd.DataFrame:
    """Ward cluster labels of the robust set."""
    return cluster(cluster_cfg, robust_set(table, rc.p_min)[DESIGN_COLUMNS])


def robust_table2(cluster_cfg: ClusterConfig, rc: RobustConfig, table: pd.DataFrame, labels: pd.DataFrame
                  ) -> pd.DataFrame:
    return table2(robust_set(table, rc.p_min), labels, cluster_cfg.n_report)


def picks(cluster_cfg: ClusterConfig, rc: RobustConfig, table: pd.DataFrame, labels: pd.DataFrame) -> pd.DataFrame:
    """The designs whose tolerance radius is computed and whose members are recorded (`representatives`)."""
    return representatives(table, robust_set(table, rc.p_min), labels, cluster_cfg.n_report)


def _no_recordings(*_: Any) -> tuple[pd.DataFrame, dict[str, bytes]]:
    return pd.DataFrame(), {}


def stages(cfg: PipelineConfig) -> list[Stage]:
    """The robust study's stages (inputs: the study values `jump`, `threshold`, `cluster_cfg`, `robust_cfg`,
    `workers` and the nominal `simulate` stage); none with `robust=off`."""
    if not cfg.robust.enabled:
        return []
    record = record_members if cfg.replay.enabled and cfg.robust.recordings > 0 else _no_recordings
    rounds = refine_stage_names(cfg.robust)
    return [
        Stage("robust designs", entering_designs, ("simulate", "threshold", "robust_cfg")),
        Stage("robust", _ensembles, ("jump", "robust_cfg", "robust designs"), chunked=True),
        *(Stage(name, _refine, ("jump", "robust_cfg", "workers", "robust", *rounds[:r]), chunked=True)
          for r, name in enumerate(rounds)),
        Stage("robust table", with_nominal, ("simulate", "robust", *rounds)),
        Stage("robust cluster", robust_labels, ("cluster_cfg", "robust_cfg", "robust table")),
        Stage("robust table2", robust_table2, ("cluster_cfg", "robust_cfg", "robust table", "robust cluster")),
        Stage("robust paper means", paper_means_ensemble, ("jump", "robust_cfg")),
        Stage("robust picks", picks, ("cluster_cfg", "robust_cfg", "robust table", "robust cluster")),
        Stage("robust tolerance", tolerance_table, ("jump", "robust_cfg", "robust picks")),
        Stage("robust recordings", record, ("jump", "robust_cfg", "robust picks", "threshold")),
    ]


def results(cfg: PipelineConfig, values: dict[str, Any]) -> RobustResults | None:
    """The robust stages' results as the report, tables and plots read them (None with `robust=off`)."""
    if not cfg.robust.enabled:
        return None
    rc = cfg.robust
    table, labels, stats = values["robust table"], values["robust cluster"], values["robust table2"]
    tolerance = values["robust tolerance"]
    recordings, files = values["robust recordings"]
    return RobustResults(
        rc=rc, entered=len(values["robust designs"]), table=table, labels=labels, table2=stats,
        paper=values["robust paper means"], tolerance=tolerance,
        radii=radii(tolerance, rc.p_min) if len(tolerance) else pd.DataFrame(),
        distances=distances_to_paper(stats, table, rc.refine) if len(table) else pd.DataFrame(),
        recordings=recordings, recording_files=files, dt_levels=dt_comparison(table, rc, cfg.sim.dt))


def write_outputs(out: Path, r: RobustResults, outcomes: pd.DataFrame, bounds: dict) -> None:
    """robust.parquet (with cluster labels), robust_table2/_paper_means/_tolerance tables, plots, the
    overview recording and the member recordings."""
    from pipeline.study import robust_plots  # matplotlib only when the stage runs

    for name, data in r.recording_files.items():
        atomic_write(out / name, lambda tmp, data=data: tmp.write_bytes(data))
    _write(out, "robust", r.table.merge(r.labels, on="design_id", how="left"), csv=False)
    _write(out, "robust_table2", r.table2)
    _write(out, "robust_paper_means", r.paper)
    _write(out, "robust_tolerance", r.tolerance)
    robust_plots.p_success_map(out / "robust_p_success.png", r.table, outcomes, bounds, r.rc.p_min)
    if len(r.tolerance):
        robust_plots.tolerance_plot(out / "robust_tolerance.png", r.tolerance, r.rc.p_min)
    robust_plots.write_robust_overview(out / "robust_overview.rrd", r.table, PAPER_MEANS)


def summary(r: RobustResults, timings: dict[str, float]) -> dict:
    """summary.json's robust block."""
    return {"entered": r.entered, "runs": int(r.table["runs"].sum()), "robust": len(robust_set(r.table, r.rc.p_min)),
            "p_min": r.rc.p_min, "seed": r.rc.seed, "dt_factors": list(r.rc.dt_factors),
            "time_robust_s": stage_time(timings)}


def headline(r: RobustResults, designs: int, threshold: float) -> str:
    """The log's line on the robust stages."""
    rc = r.rc
    return (f"[robust] {r.entered:,} of {designs:,} designs entered the ensemble (screened out: nominal "
            f"{', '.join(ens.SKIP)}, or height outside {threshold - rc.screen_below:g}-{threshold + rc.screen_above:g} "
            f"mm), {int(r.table['runs'].sum()):,} runs; {len(robust_set(r.table, rc.p_min)):,} robust designs (95 % "
            f"interval above p_min {rc.p_min:g})")


def stage_time(timings: dict[str, float]) -> float:
    """The ensemble's cost [s]: its chunked stages (ensembles and every refine round), as compared with
    `simulate`."""
    return timings.get("robust", math.nan) + sum(t for name, t in timings.items()
                                                 if name.startswith("robust refine"))
