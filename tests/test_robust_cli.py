"""`python -m pipeline.robust RUN_DIR DESIGN_ID`: the tolerance curve of a design of a finished smoke sweep
(its options' one-line errors: tests/test_options.py)."""

from __future__ import annotations

import subprocess
import sys

import pandas as pd
import pytest

# the sweep's own tolerance curve at one rho: the command under test draws its own
SWEEP = ["grid=smoke", "sim=mujoco", "robust.max_runs=16", "robust.refine=0", "robust.tolerance_runs=8",
         "robust.tolerance_rhos=[0]", "robust.recordings=0", "replay.enabled=false", "stability.factors=[]"]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("robust_cli")
    done = run("pipeline", *SWEEP, f"cache_dir={tmp / 'cache'}", f"hydra.run.dir={tmp / 'run'}")
    assert done.returncode == 0, done.stderr[-2000:]
    return tmp / "run"


@pytest.mark.slow  # a sweep as a process, then the command; its options by default: tests/test_options.py
def test_prints_and_writes_the_tolerance_curve(run_dir):
    design = int(pd.read_parquet(run_dir / "robust.parquet")["design_id"].iloc[0])
    done = run("pipeline.robust", str(run_dir), str(design), "--rho", "0,0.5,2", "--p-min", "0.05")
    assert done.returncode == 0, done.stderr
    assert f"design {design}:" in done.stdout and "tolerance radius (p above 0.05)" in done.stdout
    curve = pd.read_csv(run_dir / f"robust_tolerance_design_{design}.csv")
    assert curve["rho"].tolist() == [0.0, 0.5, 2.0] and (curve["runs"] == 8).all()
    assert ((curve["p_low"] <= curve["p_success"]) & (curve["p_success"] <= curve["p_high"])).all()
    for rho, p in zip(curve["rho"], curve["p_success"], strict=True):  # the printed table is the written one
        assert any(line.split()[:1] == [f"{rho:.3f}"] and f"{p:.3f}" in line for line in done.stdout.splitlines())
