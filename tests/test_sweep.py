"""The sweep as a cached DAG on the smoke grid: end to end, reuse, partial recomputation, resume."""

from __future__ import annotations

import importlib.metadata
import json
import os
import platform
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from sklearn.cluster import AgglomerativeClustering

from pipeline.cli import compose_config
from pipeline.model.design import PARAMETERS, make_grid
from pipeline.runs.cluster import cluster, table2
from tests.conftest import study

# At mu 0.5 the smoke grid holds one success (at the default 0.8 none), so every stage has work to do; the
# robust stages at their smallest sizes (their numbers are tests/test_robust.py's).
SMOKE = ["grid=smoke", "sim.friction=0.5", "chunk_size=20", "executor.n_jobs=2", "robust=quick", "robust.max_runs=8",
         "robust.refine_runs=8", "robust.tolerance_runs=2", "robust.recordings=2"]


def study_config(tmp: Path, *overrides: str):
    return OmegaConf.to_object(compose_config("pipeline", [*SMOKE, f"cache_dir={tmp / 'cache'}", *overrides]))


def run(tmp: Path, name: str, *overrides: str) -> tuple[dict, list[str]]:
    lines: list[str] = []
    summary = study(study_config(tmp, *overrides), tmp / name, log=lines.append)
    return summary, lines


def stage_status(lines: list[str]) -> dict[str, str]:
    status = {}
    for line in lines:
        if line.startswith("[") and ("computed" in line or "reused" in line):
            name, rest = line[1:].split("] ", 1)
            if rest.startswith("computed 0 of"):
                status[name] = "reused"
            else:
                status[name] = "computed" if rest.startswith("computed") else "reused"
    return status


def test_grid_sizes_and_bounds():
    paper = OmegaConf.to_object(compose_config("pipeline", ["grid=paper"])).grid
    table = make_grid(paper)
    assert len(table) == 21**4 == 194_481
    for p, (lo, hi) in zip(PARAMETERS, [(0, 30), (-125, -95), (-15, 15), (-238.75, -208.75)], strict=True):
        assert table[p].min() == lo and table[p].max() == hi and table[p].nunique() == 21
    assert np.allclose(np.diff(np.sort(table["y_k"].unique())), 1.5)
    coarse = OmegaConf.to_object(compose_config("pipeline", ["grid=coarse"])).grid
    assert len(make_grid(coarse)) == 11**4


def test_smoke_dag_end_to_end_then_reuse_then_cluster_change(tmp_path):
    first, lines = run(tmp_path, "run1", "replay.enabled=false")
    assert set(stage_status(lines).values()) == {"computed"}
    out = tmp_path / "run1"
    for name in ("report.md", "outcomes.parquet", "successes.csv", "table2.csv", "analytic.csv", "stability.csv",
                 "pairwise.png", "height.png", "energy.png", "loci.png", "summary.json"):
        assert (out / name).stat().st_size > 0, name
    outcomes = pd.read_parquet(out / "outcomes.parquet")
    assert len(outcomes) == 81 and outcomes["design_id"].is_unique
    assert outcomes["stop_reason"].notna().all()
    report = (out / "report.md").read_text()
    assert "| successful designs | 658 |" in report and "Parameters the paper does not give" in report
    versions = json.loads((out / "summary.json").read_text())["versions"]
    assert versions["numpy"] == np.__version__ and versions["pybullet"] == importlib.metadata.version("pybullet")
    assert versions["python"].endswith(platform.python_version()) and "requirements.lock" in versions
    assert f"numpy {np.__version__}, " in report and f"pybullet {versions['pybullet']}" in report

    again, lines = run(tmp_path, "run2", "replay.enabled=false")
    assert set(stage_status(lines).values()) == {"reused"}, lines
    assert pd.read_parquet(tmp_path / "run2" / "outcomes.parquet").equals(outcomes)

    _, lines = run(tmp_path, "run3", "replay.enabled=false", "cluster.n_clusters=2", "compare.engines=[]")
    status = stage_status(lines)
    assert status["cluster"] == "computed"
    assert "were not run in other engines" in (tmp_path / "run3" / "report.md").read_text()
    assert status["simulate"] == status["stability dt/2"] == status["grid"] == "reused"

    # the stages after simulate recompute too; robust and stability are off to keep that cheap
    _, lines = run(tmp_path, "run4", "replay.enabled=false", "sim.dt=0.002", "robust=off", "stability.factors=[]")
    assert stage_status(lines)["simulate"] == "computed"


def test_cluster_table_equals_direct_scikit_learn():
    rng = np.random.default_rng(0)
    centres = np.array([[25, -102, -5, -218], [13, -97, -5, -221], [24, -97, 9, -224]], dtype=float)
    points = np.concatenate([c + rng.normal(0, 1.5, (n, 4)) for c, n in zip(centres, (40, 25, 15), strict=True)])
    solutions = pd.DataFrame(points, columns=list(PARAMETERS))
    solutions.insert(0, "design_id", np.arange(len(points)))
    cfg = OmegaConf.to_object(compose_config("pipeline", ["cluster.n_clusters=3"])).cluster
    labels = cluster(cfg, solutions)
    stats = table2(solutions, labels, 3)
    direct = AgglomerativeClustering(n_clusters=3, linkage="ward").fit_predict(points)
    sizes = sorted(np.bincount(direct), reverse=True)
    assert stats["size"].tolist() == sizes == [40, 25, 15]
    for row in stats.itertuples(index=False):
        members = points[direct == np.argsort(-np.bincount(direct))[row.cluster - 1]]
        for i, p in enumerate(PARAMETERS):
            assert getattr(row, f"{p}_mean") == pytest.approx(members[:, i].mean(), rel=1e-12)
            assert getattr(row, f"{p}_sd") == pytest.approx(members[:, i].std(ddof=1), rel=1e-12)


@pytest.mark.slow  # three processes; the reuse of stored chunks by default: the DAG test above
def test_killed_sweep_resumes_with_finished_chunks(tmp_path):
    """kill -9 mid-sweep, run again: finished chunks are reused; the tables equal an uninterrupted run's."""
    cache = tmp_path / "cache"
    args = [sys.executable, "-m", "pipeline", "grid=smoke", f"cache_dir={cache}", "chunk_size=5",
            "executor.n_jobs=1", "replay.enabled=false", "stability.factors=[]", "robust=off"]
    proc = subprocess.Popen([*args, f"hydra.run.dir={tmp_path / 'killed'}"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True)
    chunks = cache / "chunks"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(chunks.glob("*/*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = len(list(chunks.glob("*/*.parquet")))
    assert 3 <= finished < 17, finished  # 81 designs in 17 chunks of 5: killed mid-way
    resumed = subprocess.run([*args, f"hydra.run.dir={tmp_path / 'resumed'}"], capture_output=True, text=True,
                             check=True)
    line = next(x for x in resumed.stdout.splitlines() if x.startswith("[simulate]"))
    computed, total = (int(v) for v in line.split("computed ")[1].split(" chunks")[0].split(" of "))
    assert total == 17 and computed <= 17 - finished, line
    whole = OmegaConf.to_object(compose_config("pipeline", [*args[3:], f"cache_dir={tmp_path / 'fresh'}"]))
    study(whole, tmp_path / "whole", log=lambda _: None)  # the same study uninterrupted, in this process
    for name in ("outcomes.parquet", "successes.csv", "table2.csv"):
        assert (tmp_path / "resumed" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


@pytest.mark.slow  # two studies in one process; the check of a multirun: tests/test_reliability.py
def test_multirun_gives_one_run_per_combination_and_a_summary(tmp_path):
    sweep = tmp_path / "multi"
    result = subprocess.run(
        [sys.executable, "-m", "pipeline", "-m", "grid=smoke", "sim.dt=0.001,0.002", "replay.enabled=false",
         "stability.factors=[]", "robust=off", f"cache_dir={tmp_path / 'cache'}", f"hydra.sweep.dir={sweep}"],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    summary = pd.read_csv(sweep / "summary.csv")
    assert sorted(summary["dt"]) == [0.001, 0.002] and (summary["designs"] == 81).all()
    assert len(list(sweep.glob("*/report.md"))) == 2
    counts = summary[[c for c in summary.columns if c.startswith("n_")]].sum(axis=1)
    assert (counts == 81).all()


def test_smoke_grid_same_table_and_cache_keys_on_local_and_dask(tmp_path):
    """executor=local and a 2-worker dask LocalCluster on loopback: same outcome table, bit for bit, and the
    same cache entries (keys do not depend on the executor)."""
    from pipeline.execution.runner import Runner
    from pipeline.runs.simulate import simulate
    from pipeline.sim.spec import run_spec

    tables, keys = {}, {}
    for kind in ("local", "dask"):
        cfg = study_config(tmp_path, f"executor={kind}", "executor.n_workers=2")
        cache = tmp_path / f"cache_{kind}"
        runner = Runner(cache, cfg.executor, cfg.chunk_size, log=lambda _: None)
        tables[kind] = simulate(runner, "simulate", run_spec(cfg).sweep_key(), make_grid(cfg.grid))
        keys[kind] = sorted(p.name for p in (cache / "chunks").glob("*/*.parquet"))
    assert tables["local"].equals(tables["dask"])
    assert keys["local"] == keys["dask"] and len(keys["local"]) == 5


def test_stability_neighbours_are_the_grid_cells_around_each_success():
    from pipeline.studies.sweep.stability import neighbours

    grid = OmegaConf.to_object(compose_config("pipeline", ["grid=smoke"])).grid
    designs = make_grid(grid)
    bounds = {p: list(getattr(grid, p)) for p in PARAMETERS}
    corner = designs[(designs["x_h"] == 30) & (designs["y_h"] == -95) & (designs["x_k"] == -15)
                     & (designs["y_k"] == -208.75)]
    around = neighbours(designs, corner, bounds, grid.step, 1)
    assert len(around) == 2**4  # a corner of the box has one neighbour layer inward in each parameter
    assert corner["design_id"].isin(around["design_id"]).all()
    centre = designs[(designs["x_h"] == 15) & (designs["y_h"] == -110) & (designs["x_k"] == 0)
                     & (designs["y_k"] == -223.75)]
    assert len(neighbours(designs, centre, bounds, grid.step, 1)) == 3**4
    assert neighbours(designs, centre, bounds, grid.step, 0).empty
