"""The options of `pipeline.robust`, `pipeline.replay_design` and `pipeline.view`, table-driven: every bad
option or path is exit status 2 and one line `error: NAME=value: rule` before any work. The run directory
is made without simulating (a composed config as Hydra saves it, a small outcome table)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from omegaconf import OmegaConf

from pipeline import replay_design, robust, view
from pipeline.cli import compose_config

ROOT = Path(__file__).resolve().parents[1]
MAINS = {"pipeline.robust": robust.main, "pipeline.replay_design": replay_design.main, "pipeline.view": view.main}


@pytest.fixture(scope="module")
def where(tmp_path_factory) -> Path:
    """run/ (config, outcomes, robust table, report.md), plain/ (no robust table), searched/ (an optimize run's
    config), empty/, a_file, a directory d.csv."""
    root = tmp_path_factory.mktemp("options")
    for name, tables in (("run", ("outcomes", "robust")), ("plain", ("outcomes",))):
        (root / name / ".hydra").mkdir(parents=True)
        OmegaConf.save(compose_config("pipeline", ["grid=smoke"]), root / name / ".hydra" / "config.yaml")
        for table in tables:
            pd.DataFrame({"design_id": [1, 2]}).to_parquet(root / name / f"{table}.parquet")
    (root / "run" / "report.md").write_text("# jumpwire report\n")
    (root / "searched" / ".hydra").mkdir(parents=True)  # what python -m pipeline.optimize leaves
    OmegaConf.save(compose_config("optimize", []), root / "searched" / ".hydra" / "config.yaml")
    (root / "searched" / ".hydra" / "hydra.yaml").write_text("hydra:\n  job:\n    name: optimize\n")
    (root / "empty").mkdir()
    (root / "d.csv").mkdir()
    (root / "a_file").write_text("not a directory")
    return root


CASES = [  # (entry point, arguments, what the line says); {w} is the fixture's directory
    ("pipeline.robust", [], "the following arguments are required: RUN_DIR, DESIGN_ID"),
    ("pipeline.robust", ["{w}/missing", "1"], "RUN_DIR={w}/missing: no such run directory"),
    ("pipeline.robust", ["{w}/a_file", "1"], "RUN_DIR={w}/a_file: is a file, not a run directory"),
    ("pipeline.robust", ["{w}/empty", "1"], "RUN_DIR={w}/empty: no .hydra/config.yaml"),
    ("pipeline.robust", ["{w}/plain", "1"], "RUN_DIR={w}/plain: no robust results"),
    ("pipeline.robust", ["{w}/searched", "1"], "RUN_DIR={w}/searched: a search's (python -m pipeline.optimize) "
                                               "run directory, not a sweep's (python -m pipeline): its answer is "
                                               "optimize.md"),
    ("pipeline.replay_design", ["{w}/searched", "1"], "RUN_DIR={w}/searched: a search's (python -m pipeline.optimize)"),
    ("pipeline.robust", ["{w}/run", "x"], "DESIGN_ID=x: must be a design_id"),
    ("pipeline.robust", ["{w}/run", "-3"], "DESIGN_ID=-3: must be a design_id"),
    ("pipeline.robust", ["{w}/run", "7"], "DESIGN_ID=7: not in {w}/run/outcomes.parquet"),
    ("pipeline.robust", ["{w}/run", "1", "--rho", "0.5,abc"], "--rho=0.5,abc: must be comma-separated numbers"),
    ("pipeline.robust", ["{w}/run", "1", "--rho", "1,0.5"], "--rho=1,0.5: must list at least 1 tolerance, each >= 0"),
    ("pipeline.robust", ["{w}/run", "1", "--rho", "-1"], "--rho=-1: must list at least 1 tolerance, each >= 0 mm"),
    ("pipeline.robust", ["{w}/run", "1", "--p-min", "1.5"], "--p-min=1.5: must be in (0, 1)"),
    ("pipeline.robust", ["{w}/run", "1", "--p-min", "high"], "--p-min=high: must be a number"),
    ("pipeline.robust", ["{w}/run", "1", "--out", "{w}/x.txt"], "--out={w}/x.txt: must end in .csv"),
    ("pipeline.robust", ["{w}/run", "1", "--out", "{w}/d.csv"], "--out={w}/d.csv: is a directory"),
    ("pipeline.robust", ["{w}/run", "1", "--out", "{w}/a_file/x.csv"], "its directory {w}/a_file: is a file"),
    ("pipeline.robust", ["{w}/run", "1", "--out", "/proc/x.csv"], "its directory /proc: cannot write in /proc"),
    ("pipeline.robust", ["{w}/run", "1", "--bogus"], "unrecognized arguments: --bogus"),
    ("pipeline.replay_design", ["{w}/run"], "the following arguments are required: DESIGN_ID"),
    ("pipeline.replay_design", ["{w}/a_file", "1"], "RUN_DIR={w}/a_file: is a file, not a run directory"),
    ("pipeline.replay_design", ["{w}/missing", "1"], "RUN_DIR={w}/missing: no such run directory"),
    ("pipeline.replay_design", ["{w}/empty", "1"], "RUN_DIR={w}/empty: no .hydra/config.yaml"),
    ("pipeline.replay_design", ["{w}/run", "seven"], "DESIGN_ID=seven: must be a design_id"),
    ("pipeline.replay_design", ["{w}/run", "7"], "DESIGN_ID=7: not in {w}/run/outcomes.parquet"),
    ("pipeline.replay_design", ["{w}/run", "1", "--out", "{w}/x.txt"], "--out={w}/x.txt: must end in .rrd"),
    ("pipeline.replay_design", ["{w}/run", "1", "--out", "/proc/x.rrd"], "its directory /proc: cannot write"),
    ("pipeline.view", ["a", "b"], "unrecognized arguments: b"),
    ("pipeline.view", ["--bogus"], "unrecognized arguments: --bogus"),
    ("pipeline.view", ["{w}/missing.rrd"], "RECORDING={w}/missing.rrd: no such file or directory"),
    ("pipeline.view", ["{w}/empty"], "RECORDING={w}/empty: no overview.rrd below it"),
    ("pipeline.view", ["{w}/run/report.md"], "RECORDING={w}/run/report.md: not a Rerun recording (an .rrd file"),
]


@pytest.mark.parametrize(("module", "args", "says"), CASES, ids=[f"{m} {' '.join(a)}" for m, a, _ in CASES])
def test_a_bad_option_is_one_line_and_exit_2(where, module, args, says, capsys):
    argv = [a.format(w=where) for a in args]
    try:
        status = MAINS[module](argv)
    except SystemExit as stop:  # argparse's errors exit
        status = stop.code
    out, err = capsys.readouterr()
    assert status == 2 and not out, (argv, out, err)
    assert err.startswith("error: ") and err.count("\n") == 1 and says.format(w=where) in err, (argv, err)
    assert sorted(p.name for p in where.iterdir()) == ["a_file", "d.csv", "empty", "plain", "run",
                                                       "searched"]  # nothing new


def test_each_entry_point_as_a_process_prints_exactly_one_line(where):
    for module, args, says in (next(c for c in CASES if c[0] == m and c[1]) for m in MAINS):
        argv = [a.format(w=where) for a in args]
        done = subprocess.run([sys.executable, "-m", module, *argv], capture_output=True, text=True, timeout=120,
                              cwd=where, env={**os.environ, "PYTHONPATH": str(ROOT)})
        assert done.returncode == 2 and not done.stdout, (module, done.stderr)
        assert done.stderr.splitlines() == [done.stderr.strip()] and says.format(w=where) in done.stderr, done.stderr


@pytest.mark.parametrize("module", list(MAINS))
def test_help_says_what_it_does_costs_and_an_example(module, capsys):
    with pytest.raises(SystemExit) as stop:
        MAINS[module](["--help"])
    text = capsys.readouterr().out
    assert stop.value.code == 0 and "Cost:" in text and "python -m " + module in text, text
