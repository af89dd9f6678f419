"""`python -m pipeline.jump ... jump.record=true`: one jump's recording in a run directory, the same file the
sweep's replay stage writes for that design."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf
from rerun.chunk import RrdReader

from pipeline.cli import compose_config
from pipeline.config import DesignConfig
from pipeline.sim.jumper import simulate
from pipeline.sim.outcome import SUCCESS
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep.replays import render
from pipeline.view import viewer
from tests.test_replay import PICKED_AT, SUCCESS_DESIGN

DESIGN = DesignConfig(*(float(o.split("=")[1]) for o in SUCCESS_DESIGN))


def record(tmp: Path, *overrides: str) -> tuple[Path, str]:
    """Run the entry point with jump.record=true into `tmp/run`; (the recording, stdout)."""
    done = subprocess.run([sys.executable, "-m", "pipeline.jump", *overrides, "jump.record=true",
                           f"hydra.run.dir={tmp}/run"], cwd=tmp, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return tmp / "run" / "jump.rrd", done.stdout


def sweep_replay(tmp: Path, *overrides: str) -> Path:
    """The sweep's replay stage (`pipeline.studies.sweep.replays.render`) on DESIGN, as a smoke-grid sweep runs it."""
    spec = run_spec(OmegaConf.to_object(compose_config("pipeline", ["grid=smoke", *overrides])))
    outcome, _ = simulate(spec.with_design(DESIGN))
    rows = pd.DataFrame([{"design_id": 7, **DESIGN.__dict__, **outcome.as_row()}])
    table, files = render(spec, rows, pd.DataFrame([{"design_id": 7, "reason": outcome.category}]))
    assert table["reproduced"].all()
    path = tmp / f"sweep_{outcome.category}.rrd"
    path.write_bytes(files[f"replay/{outcome.category}_design_7.rrd"])
    return path


def same_content(a: Path, b: Path) -> subprocess.CompletedProcess:
    return subprocess.run([viewer(), "rrd", "compare", str(a), str(b)], capture_output=True, text=True, timeout=300)


def test_recorded_jump_is_the_sweeps_replay(tmp_path):
    path, out = record(tmp_path, *SUCCESS_DESIGN, PICKED_AT)
    assert "outcome         success" in out
    assert "recording run/jump.rrd   (open: python -m pipeline.view run/jump.rrd)" in out.splitlines()[-1]
    assert (tmp_path / "run" / ".hydra" / "config.yaml").is_file()  # a run directory like the sweep's
    assert not (tmp_path / "run" / "jump.rrd.tmp").exists()
    replay = sweep_replay(tmp_path, PICKED_AT)
    assert replay.name == f"sweep_{SUCCESS}.rrd"
    done = same_content(path, replay)
    assert done.returncode == 0, done.stdout + done.stderr
    # the comparison tells recordings apart: the same design at another friction is another jump
    other = same_content(path, sweep_replay(tmp_path, "sim.friction=0.8"))
    assert other.returncode != 0


def test_plain_jump_writes_nothing_and_the_winner_records_in_any_engine(tmp_path):
    done = subprocess.run([sys.executable, "-m", "pipeline.jump", "sim=mujoco"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert list(tmp_path.iterdir()) == [] and "recording" not in done.stdout
    path, out = record(tmp_path, "+optimized=best", "sim=mujoco")
    (store,) = RrdReader(path).recordings()
    assert store.application_id == "jumpwire"
    text = [c.to_record_batch().column("TextDocument:text").to_pylist()[0][0]
            for c in RrdReader(path).stream().to_chunks() if c.entity_path == "/info/jump"]
    assert "robot optimize-seed0" in text[0] and "engine mujoco" in text[0]
