"""Replay on demand: a real (smoke-grid) sweep, then `pipeline.replay_design` on its run directory."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from rerun.chunk import RrdReader

from pipeline.cli.rundir import ReplayInputError, load_config
from pipeline.config import DesignConfig
from pipeline.model.design import PARAMETERS
from pipeline.outputs.recordings.jump import jump_recording_id
from pipeline.replay_design import main, replay_design
from pipeline.sim.jumper import settings_line
from pipeline.sim.outcome import DEGENERATE, FELL, SUCCESS, TOO_LOW
from pipeline.sim.spec import run_spec

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> tuple[Path, pd.DataFrame]:
    """`python -m pipeline grid=smoke` (81 designs, ~10 s) into a fresh run directory and cache; the robust and
    stability stages are off: a replay reproduces the nominal sweep's table, which they do not change."""
    tmp = tmp_path_factory.mktemp("sweep")
    # at mu 0.5 the smoke grid holds a success (at the default 0.8 none), which the tests replay
    cmd = [sys.executable, "-m", "pipeline", "grid=smoke", "sim.friction=0.5", f"cache_dir={tmp}/cache",
           f"hydra.run.dir={tmp}/run", "replay.enabled=false", "robust=off", "stability.factors=[]"]
    done = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    run = tmp / "run"
    assert (run / ".hydra" / "config.yaml").is_file()
    return run, pd.read_parquet(run / "outcomes.parquet")


def first(table: pd.DataFrame, category: str) -> int:
    ids = table.loc[table["category"] == category, "design_id"]
    assert len(ids), f"the smoke grid has no {category} design"
    return int(ids.iloc[0])


@pytest.mark.parametrize("category", [SUCCESS, FELL, TOO_LOW])
def test_replay_reproduces_the_sweep(sweep, category):
    run, table = sweep
    design_id = first(table, category)
    path, diff = replay_design(run, design_id, None)
    assert diff == {}
    assert path == run / "replay" / f"design_{design_id}.rrd" and path.is_file()
    assert not path.with_suffix(".rrd.tmp").exists()
    # the file reads back as this design's recording under the sweep's settings
    row = table[table["design_id"] == design_id].iloc[0]
    design = DesignConfig(*(float(row[p]) for p in PARAMETERS))
    reader = RrdReader(path)
    (store,) = reader.recordings()
    assert store.recording_id == jump_recording_id(design, settings_line(run_spec(load_config(run))))
    chunks = list(reader.stream().to_chunks())
    text = [c.to_record_batch().column("TextDocument:text").to_pylist()[0][0] for c in chunks
            if c.entity_path == "/info/jump" and "TextDocument:text" in c.to_record_batch().schema.names]
    assert len(text) == 1 and f"# Jump: {category}" in text[0]
    steps = [len(c.to_record_batch()) for c in chunks if c.entity_path == "/plots/height" and not c.is_static]
    assert sum(steps) == int(row["steps"]) + 1  # every state, the crouch and the final one included


def test_command_line_and_out(sweep, tmp_path, capsys):
    run, table = sweep
    design_id = first(table, SUCCESS)
    out = tmp_path / "mine" / "win.rrd"
    assert main([str(run), str(design_id), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert out.is_file() and str(out) in printed and "outcome matches the sweep's table" in printed
    assert "success" in printed


def test_mismatch_is_reported_with_exit_1(sweep, tmp_path, capsys):
    """A table that the replay cannot reproduce (here: doctored) names each differing field, exit 1."""
    run, table = sweep
    fake = tmp_path / "run"
    (fake / ".hydra").mkdir(parents=True)
    (fake / ".hydra" / "config.yaml").write_text((run / ".hydra" / "config.yaml").read_text())
    design_id = first(table, TOO_LOW)
    doctored = table.copy()
    at = doctored["design_id"] == design_id
    doctored.loc[at, "height"] += 1e-9
    doctored.loc[at, "steps"] += 1
    doctored.to_parquet(fake / "outcomes.parquet", index=False)
    path, diff = replay_design(fake, design_id, None)
    assert set(diff) == {"height", "steps"} and path.is_file()
    assert diff["steps"][0] == diff["steps"][1] + 1
    assert main([str(fake), str(design_id)]) == 1
    printed = capsys.readouterr().out
    assert "outcome differs from the sweep's table in 2 field(s)" in printed
    assert "  height: table " in printed and "  steps: table " in printed


def test_a_design_that_was_not_simulated_is_one_line(sweep, capsys):
    """The options' own checks are in tests/test_options.py; this one needs a real sweep's row."""
    run, table = sweep
    assert main([str(run), str(first(table, DEGENERATE))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: DESIGN_ID=") and "not simulated: nothing to replay" in err and err.count("\n") == 1
    with pytest.raises(ReplayInputError, match="DESIGN_ID=.*: not in"):
        replay_design(run, int(table["design_id"].max()) + 1, None)


def test_command_line_as_a_process(sweep, tmp_path):
    """The real entry point: the bad-input line on stderr and status 2; a good run, status 0."""
    run, table = sweep
    bad = subprocess.run([sys.executable, "-m", "pipeline.replay_design", str(tmp_path / "nowhere"), "3"],
                         capture_output=True, text=True, cwd=REPO, timeout=120)
    lines = [line for line in bad.stderr.splitlines() if not line.startswith("pybullet build time")]
    assert bad.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: ")
    good = subprocess.run([sys.executable, "-m", "pipeline.replay_design", str(run), str(first(table, FELL)),
                           "--out", str(tmp_path / "fell.rrd")], capture_output=True, text=True, cwd=REPO,
                          timeout=120)
    assert good.returncode == 0, good.stderr
    assert "outcome matches the sweep's table" in good.stdout and (tmp_path / "fell.rrd").is_file()
