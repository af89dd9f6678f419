"""The robust study as stages of the sweep's DAG, after the nominal sweep: screen the nominal outcomes,
simulate the ensembles (a chunked job of the runner: parallel, cached per chunk, crash retries and
resume like the simulate stage), refine the best designs, take the robust set (Wilson interval above
`robust.p_min`), cluster it (Ward, Table 2), evaluate the paper's cluster means, the tolerance radius of
the representatives and record ensemble members side by side; `results` gathers them."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import pandas as pd

from pipeline.config import ClusterConfig, DesignConfig, PipelineConfig, RobustConfig
from pipeline.ensembles import ensemble as ens
from pipeline.ensembles.members import record_members
from pipeline.ensembles.ranking import robust_set
from pipeline.execution.executor import worker_count
from pipeline.execution.runner import ChunkJob, Runner, Stage
from pipeline.model.design import DESIGN_COLUMNS, PARAMETERS, design_of
from pipeline.model.robot import build_robot
from pipeline.runs.cluster import cluster, table2
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import RunSpec
from pipeline.studies.sweep.robust.results import RobustResults
from pipeline.studies.sweep.robust.select import (
    distances_to_paper,
    dt_comparison,
    radii,
    refine_config,
    refine_stage_names,
    refined_so_far,
    representatives,
    to_refine,
    with_refined,
)


def simulate_ensembles(runner: Runner, name: str, spec: RunSpec, rc: RobustConfig,
                       designs: pd.DataFrame) -> pd.DataFrame:
    """Ensemble rows for `designs` through the runner (chunks of rc.chunk_size designs)."""
    return runner.map(name, ens.ensemble_job(spec, rc), designs, rc.chunk_size)


def refine(runner: Runner, spec: RunSpec, rc: RobustConfig, table: pd.DataFrame) -> pd.DataFrame:
    """`with_refined` of the table and its refined designs' full ensembles, `rc.refine_rounds` rounds
    (benchmarks use it; the study runs the same rounds as declared stages)."""
    for name in refine_stage_names(rc):
        top = to_refine(table, rc)
        if not len(top):
            break
        table = with_refined(table, simulate_ensembles(runner, name, spec,
                                                       refine_config(rc, len(top), worker_count(runner.executor)), top))
    return table


def paper_means_ensemble(spec: RunSpec, rc: RobustConfig) -> pd.DataFrame:
    """Every paper cluster mean's own p_success: the full ensemble (max_runs) at each mean."""
    full = replace(rc, sequential=False)  # max_runs at each mean
    jumper = Jumper(spec)
    means = spec.robot.paper_means()
    try:
        designs = [DesignConfig(*m) for m in means.values()]
        rows = ens.ensemble(jumper, designs, full)
    finally:
        jumper.close()
    table = pd.DataFrame(rows, columns=ens.columns(rc))
    table.insert(0, "paper_cluster", list(means))
    for i, p in enumerate(PARAMETERS):
        table.insert(1 + i, p, [m[i] for m in means.values()])
    return table


def tolerance_table(spec: RunSpec, rc: RobustConfig, picks: pd.DataFrame) -> pd.DataFrame:
    """p_success per pulley tolerance rho for each picked design (columns design_id, label, x_h..y_k)."""
    if not len(picks):
        return pd.DataFrame()
    jumper = Jumper(spec)
    rows = []
    try:
        for pick in picks.itertuples(index=False):
            design = design_of(pick)
            curve = ens.tolerance_curve(jumper, design, rc)
            for key in ("label", *reversed(DESIGN_COLUMNS)):
                curve.insert(0, key, getattr(pick, key))
            rows.append(curve)
    finally:
        jumper.close()
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def entering_designs(outcomes: pd.DataFrame, threshold: float, rc: RobustConfig) -> pd.DataFrame:
    """The designs (design_id and coordinates) that enter the ensemble (`pipeline.ensembles.ensemble.entering`)."""
    return outcomes.loc[ens.entering(outcomes, threshold, rc), DESIGN_COLUMNS].reset_index(drop=True)


def _ensembles(spec: RunSpec, rc: RobustConfig, designs: pd.DataFrame) -> tuple[ChunkJob, pd.DataFrame, int]:
    return ens.ensemble_job(spec, rc), designs, rc.chunk_size


def _refine(spec: RunSpec, rc: RobustConfig, n_workers: int, table: pd.DataFrame, *rounds: pd.DataFrame
            ) -> tuple[ChunkJob, pd.DataFrame, int]:
    """One refine round: the best designs not yet refined, given the earlier rounds' refined rows."""
    top = to_refine(refined_so_far(table, rounds), rc)
    full = refine_config(rc, len(top), n_workers)
    return ens.ensemble_job(spec, full), top, full.chunk_size


def with_nominal(outcomes: pd.DataFrame, table: pd.DataFrame, *rounds: pd.DataFrame) -> pd.DataFrame:
    """The ensemble table with every round's refined rows, the nominal category and height of each design."""
    return refined_so_far(table, rounds).merge(outcomes[["design_id", "category", "height"]].rename(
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
    """The robust study's stages (inputs: the study values `spec`, `threshold`, `cluster_cfg`, `robust_cfg`,
    `workers` and the nominal `simulate` stage); none with `robust=off`."""
    if not cfg.robust.enabled:
        return []
    record = record_members if cfg.replay.enabled and cfg.robust.recordings > 0 else _no_recordings
    rounds = refine_stage_names(cfg.robust)
    return [
        Stage("robust designs", entering_designs, ("simulate", "threshold", "robust_cfg")),
        Stage("robust", _ensembles, ("spec", "robust_cfg", "robust designs"), chunked=True),
        *(Stage(name, _refine, ("spec", "robust_cfg", "workers", "robust", *rounds[:r]), chunked=True)
          for r, name in enumerate(rounds)),
        Stage("robust table", with_nominal, ("simulate", "robust", *rounds)),
        Stage("robust cluster", robust_labels, ("cluster_cfg", "robust_cfg", "robust table")),
        Stage("robust table2", robust_table2, ("cluster_cfg", "robust_cfg", "robust table", "robust cluster")),
        Stage("robust paper means", paper_means_ensemble, ("spec", "robust_cfg")),
        Stage("robust picks", picks, ("cluster_cfg", "robust_cfg", "robust table", "robust cluster")),
        Stage("robust tolerance", tolerance_table, ("spec", "robust_cfg", "robust picks")),
        Stage("robust recordings", record, ("spec", "robust_cfg", "robust picks")),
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
        distances=(distances_to_paper(stats, table, rc.refine, build_robot(cfg.robot).paper_means()) if len(table)
                   else pd.DataFrame()),
        recordings=recordings, recording_files=files, dt_levels=dt_comparison(table, rc, cfg.sim.dt))
