"""Reliability: bad input gets a clear error, faults lose nothing (README "Guarantees").

The chunk functions that crash their worker live at module level, and this module imports little at
the top: loky's workers import it (by reference) every time they are restarted after a crash.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pipeline.runs.simulate import simulate, simulate_chunk
from pipeline.sim.outcome import ENGINE_CRASH

SMOKE = ["grid=smoke", "chunk_size=20", "executor.n_jobs=2", "replay.enabled=false", "stability.factors=[]",
         "robust=off"]  # these tests count the nominal stages' cache entries
BAD_DESIGN = 40  # the smoke grid's centre (a real simulation), first design of its third chunk
EDIT_AT = 5  # design_id at which `editing_chunk` edits the file named by EDITED
EDITED = "JUMPWIRE_TEST_EDITED"


def crashing_chunk(cfg, designs: pd.DataFrame) -> pd.DataFrame:
    """simulate_chunk, except that the worker dies (SIGABRT, as a segfault would kill it) on BAD_DESIGN."""
    if BAD_DESIGN in set(designs["design_id"]):
        with contextlib.suppress(ImportError, ValueError, OSError):
            import resource

            resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # no core file
        os.abort()
    return simulate_chunk(cfg, designs)


def editing_chunk(cfg, designs: pd.DataFrame) -> pd.DataFrame:
    """simulate_chunk, editing a source file of the simulation while it runs design EDIT_AT."""
    if EDIT_AT in set(designs["design_id"]):
        path = Path(os.environ[EDITED])
        path.write_text(path.read_text() + "\n# edited during the sweep\n")
    return simulate_chunk(cfg, designs)


def study_config(cache: Path, *overrides: str):
    from omegaconf import OmegaConf

    from pipeline.cli import compose_config

    return OmegaConf.to_object(compose_config("pipeline", [*SMOKE, f"cache_dir={cache}", *overrides]))


def run_study(cache: Path, out: Path, *overrides: str) -> list[str]:
    from tests.conftest import study

    lines: list[str] = []
    study(study_config(cache, *overrides), out, log=lines.append)
    return lines


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120, env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})


@pytest.fixture
def fresh_versions():
    """code_version is cached per process: forget what a test computed under patched sources."""
    from pipeline.execution.cache import code_version

    code_version.cache_clear()
    yield
    code_version.cache_clear()


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    """One uninterrupted smoke sweep: the reference the fault tests must reproduce byte for byte."""
    root = tmp_path_factory.mktemp("clean")
    run_study(root / "cache", root / "out")
    return root


# 1. Bad input: exit status 2, one line naming key, value and rule, before anything starts.

BAD_INPUT = [
    (["grid=nope"], "grid/nope"),
    (["cluster.foo=1"], "cluster.foo"),
    (["chunk_size=1.5"], "chunk_size"),
    (["grid.step=abc"], "grid.step"),
    (["grid.x_h=null"], "grid.x_h=null"),
    (["grid.step=0"], "grid.step=0: must be > 0"),
    (["grid.step=-1.5"], "grid.step=-1.5: must be > 0"),
    (["grid.x_h=[30,0]"], "grid.x_h=[30,0]: must be [lo, hi] with lo <= hi"),
    (["grid.step=0.001"], "gives 810,108,005,400,120,001 designs, more than grid.max_designs"),
    (["sim.dt=0"], "sim.dt=0: must be in (0, 0.01] s"),
    (["sim.friction=-0.1"], "sim.friction=-0.1: must be >= 0"),
    (["sim.restitution=1.5"], "sim.restitution=1.5: must be in [0, 1]"),
    (["actuator.tension=-10"], "actuator.tension=-10: must be >= 0"),
    (["robot.p3a=[0,0]"], "robot.p3a=[0.0, 0.0]: the wire end lies on the ankle axis"),
    (["-m", "sim.dt=0.001,-1"], "sim.dt=-1: must be in (0, 0.01] s"),
    (["-m", "tendon=wire,nope"], "tendon/nope"),
]


def bad_input_args(case: int, where: Path) -> list[str]:
    """The case's command line; should the check miss, nothing runs in the checkout or its cache."""
    where.mkdir()
    return [*BAD_INPUT[case][0], f"cache_dir={where / 'cache'}", f"hydra.run.dir={where / 'out'}",
            f"hydra.sweep.dir={where / 'out'}"]


def assert_bad_input_line(case: int, result: subprocess.CompletedProcess) -> None:
    args, named = BAD_INPUT[case]
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, (args, result.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0], (args, result.stderr)
    assert "Traceback" not in result.stderr and not result.stdout, args


def test_bad_input_exits_2_with_one_line(tmp_path, monkeypatch, capsys):
    """`pipeline.__main__.main()` in-process, with the argv and working directory the process would have."""
    from pipeline import __main__ as entry

    for case in range(len(BAD_INPUT)):
        where = tmp_path / str(case)
        monkeypatch.setattr(sys, "argv", ["pipeline", *bad_input_args(case, where)])
        monkeypatch.chdir(where)
        with pytest.raises(SystemExit) as done:
            entry.main()
        out, err = capsys.readouterr()
        assert_bad_input_line(case, subprocess.CompletedProcess(sys.argv, done.value.code, out, err))
    assert not list(tmp_path.glob("*/out")) and not list(tmp_path.glob("*/cache"))  # nothing started


def test_bad_input_as_a_process_exits_2_with_one_line(tmp_path):
    """The real process (exit status, nothing else on stderr) for a single run and a multirun."""
    cases = [0, next(k for k, (args, _) in enumerate(BAD_INPUT) if args[0] == "-m")]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda k: cli(*bad_input_args(k, tmp_path / str(k)), cwd=tmp_path / str(k)), cases))
    for case, result in zip(cases, results, strict=True):
        assert_bad_input_line(case, result)
    assert not list(tmp_path.glob("*/out")) and not list(tmp_path.glob("*/cache"))  # nothing started


def test_multirun_check_covers_every_swept_value_beyond_the_cap(monkeypatch):
    from pipeline import cli
    from pipeline.cli import overrides as cli_module

    monkeypatch.setattr(cli_module, "MAX_CHECKED_COMBINATIONS", 6)  # 3 x 3 x 2 = 18 combinations: too many
    sweep = ["sim.dt=0.001,0.002,0.003", "sim.friction=0.5,0.6,0.7", "tendon=wire,eq1"]
    combos = cli_module.combinations(sweep)
    assert len(combos) == 1 + 2 + 2 + 1
    for k, override in enumerate(sweep):  # every swept value is composed at least once
        key, values = override.split("=")
        assert {c[k] for c in combos} == {f"{key}={v}" for v in values.split(",")}
    with pytest.raises(cli.UsageError, match=r"sim.friction=-1: must be >= 0"):
        cli.check("pipeline", ["-m", sweep[0], "sim.friction=0.5,0.6,-1", sweep[2]])


# 2. Degenerate designs of the grid are outcomes, not errors.

def test_degenerate_designs_are_outcomes(clean):
    from pipeline.sim.outcome import CATEGORIES, DEGENERATE

    outcomes = pd.read_parquet(clean / "out" / "outcomes.parquet")
    assert len(outcomes) == 81 and outcomes["design_id"].is_unique
    assert outcomes["category"].notna().all() and outcomes["stop_reason"].notna().all()
    assert set(outcomes["category"]) <= set(CATEGORIES)
    degenerate = outcomes[outcomes["category"] == DEGENERATE]
    # P1a on the hip (x_h, y_h) = (0, -125): 9 designs; P2a on the knee (x_k, y_k) = (0, -238.75): 9; 1 both
    assert len(degenerate) == 17
    assert degenerate["height"].isna().all() and (degenerate["steps"] == 0).all()
    assert "degenerate_geometry" in (clean / "out" / "report.md").read_text()


# 3. The cache is never reused under other code.

def test_code_version_follows_transitive_sources(tmp_path, monkeypatch, fresh_versions):
    from pipeline.execution import cache

    files = {"pipeline.fake_stage": tmp_path / "stage.py", "pipeline.fake_helper": tmp_path / "helper.py",
             "pipeline.fake_unrelated": tmp_path / "unrelated.py"}
    files["pipeline.fake_stage"].write_text("def run():\n    from pipeline.fake_helper import f\n    return f()\n")
    files["pipeline.fake_helper"].write_text("def f():\n    return 1\n")
    files["pipeline.fake_unrelated"].write_text("X = 1\n")
    real = cache._source
    monkeypatch.setattr(cache, "_source", lambda name: files.get(name) or real(name))
    before = cache.code_version("pipeline.fake_stage")
    files["pipeline.fake_unrelated"].write_text("X = 2\n")
    assert cache.changed_sources("pipeline.fake_stage") == []
    files["pipeline.fake_helper"].write_text("def f():\n    return 2\n")
    assert cache.changed_sources("pipeline.fake_stage") == [str(files["pipeline.fake_helper"])]
    cache.code_version.cache_clear()
    assert cache.code_version("pipeline.fake_stage") != before

    # The real simulate stage depends on pipeline.sim.outcome (through pipeline.jump); clustering does not.
    simulate, clustering = cache.code_version("pipeline.runs.simulate", "pybullet"), \
        cache.code_version("pipeline.runs.cluster")
    assert cache.code_version("pipeline.runs.simulate", "mujoco") != simulate
    edited = tmp_path / "outcome.py"
    edited.write_text(real("pipeline.sim.outcome").read_text() + "\n# an edit\n")
    files["pipeline.sim.outcome"] = edited
    cache.code_version.cache_clear()
    assert cache.code_version("pipeline.runs.simulate", "pybullet") != simulate
    assert cache.code_version("pipeline.runs.cluster") == clustering


def test_runner_keys_follow_code_version(clean, tmp_path, monkeypatch, fresh_versions):
    """Chunks and stage results stored under older code are not loaded."""
    from pipeline.execution import cache
    from pipeline.execution.runner import Runner
    from pipeline.model.design import make_grid
    from pipeline.sim.spec import run_spec

    cfg = study_config(tmp_path / "cache", "executor.n_jobs=1", "chunk_size=3")
    designs = pd.read_parquet(clean / "out" / "outcomes.parquet").iloc[:6][["design_id", "x_h", "y_h", "x_k", "y_k"]]
    lines: list[str] = []
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, lines.append)
    first = simulate(runner, "simulate", run_spec(cfg).sweep_key(), designs)
    runner.stage("grid", make_grid, cfg.grid)
    simulate(runner, "simulate", run_spec(cfg).sweep_key(), designs)
    runner.stage("grid", make_grid, cfg.grid)
    assert [x.split(" (")[0] for x in lines] == ["[simulate] computed 2 of 2 chunks, reused 0", "[grid] computed",
                                                 "[simulate] computed 0 of 2 chunks, reused 2", "[grid] reused"]
    real = cache._source
    for module in ("pipeline.sim.outcome", "pipeline.model.design"):
        copy = tmp_path / f"{module}.py"
        copy.write_text(real(module).read_text() + "\n# a newer version\n")
    monkeypatch.setattr(cache, "_source", lambda name: tmp_path / f"{name}.py"
                        if name in ("pipeline.sim.outcome", "pipeline.model.design") else real(name))
    cache.code_version.cache_clear()
    lines.clear()
    again = simulate(runner, "simulate", run_spec(cfg).sweep_key(), designs)
    runner.stage("grid", make_grid, cfg.grid)
    assert [x.split(" (")[0] for x in lines] == ["[simulate] computed 2 of 2 chunks, reused 0", "[grid] computed"]
    pd.testing.assert_frame_equal(again, first)


def test_sweep_stops_when_a_simulation_source_changes(clean, tmp_path, monkeypatch, fresh_versions):
    from pipeline.execution import cache
    from pipeline.execution.runner import Runner, SourceChanged
    from pipeline.sim.spec import run_spec

    real = cache._source
    copy = tmp_path / "outcome.py"
    copy.write_text(real("pipeline.sim.outcome").read_text())
    monkeypatch.setattr(cache, "_source", lambda name: copy if name == "pipeline.sim.outcome" else real(name))
    monkeypatch.setenv(EDITED, str(copy))
    cfg = study_config(tmp_path / "cache", "executor.n_jobs=1", "chunk_size=3")
    designs = pd.read_parquet(clean / "out" / "outcomes.parquet").iloc[:9][["design_id", "x_h", "y_h", "x_k", "y_k"]]
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, lambda _line: None)
    with pytest.raises(SourceChanged, match="outcome.py changed on disk since this run started"):
        simulate(runner, "simulate", run_spec(cfg).sweep_key(), designs, chunk_fn=editing_chunk)
    assert len(list((tmp_path / "cache" / "chunks").glob("*/*.parquet"))) == 1  # design EDIT_AT's chunk: not stored


# 4. Corrupted or truncated cache entries are recomputed, never loaded.

def _stage_entries(cache: Path) -> dict[str, Path]:
    """output.pkl of each joblib.Memory stage entry, by the stage function's name."""
    entries = {}
    for meta in (cache / "stages").rglob("metadata.json"):
        fn = pd.read_json(meta, typ="series")["input_args"]["fn"].split()[1]
        entries[fn] = meta.parent / "output.pkl"
    return entries


def flip_in_column(path: Path, column: str) -> None:
    """Flip one bit near the end of `column`'s last data page (inside the data, past the page header)."""
    import pyarrow.parquet as pq

    group = pq.ParquetFile(path).metadata.row_group(0)
    meta = next(group.column(i) for i in range(group.num_columns) if group.column(i).path_in_schema == column)
    end = (meta.dictionary_page_offset or meta.data_page_offset) + meta.total_compressed_size
    data = bytearray(path.read_bytes())
    data[end - 3] ^= 0x04
    path.write_bytes(bytes(data))


def test_corrupted_cache_entries_are_recomputed(clean, tmp_path):
    cache = tmp_path / "cache"
    shutil.copytree(clean / "cache", cache)
    chunks = sorted((cache / "chunks").glob("*/*.parquet"))
    chunks[2].write_bytes(chunks[2].read_bytes()[: chunks[2].stat().st_size // 2])  # truncated
    flip_in_column(chunks[3], "height")  # one flipped bit in the data of a column
    entries = _stage_entries(cache)
    assert {"make_grid", "successes", "cluster", "analyse_sample"} <= set(entries)
    grid = entries["make_grid"]
    grid.write_bytes(grid.read_bytes()[:100])  # truncated
    labels = bytearray(entries["cluster"].read_bytes())
    labels[len(labels) // 2] ^= 0xFF  # a flipped byte
    entries["cluster"].write_bytes(bytes(labels))
    entries["successes"].write_bytes(pickle.dumps(("0" * 32, pd.DataFrame())))  # a valid pickle of garbage

    lines = run_study(cache, tmp_path / "out")
    assert any(x.startswith("[cache] unreadable chunk") for x in lines), lines
    assert sum(x.startswith("[cache] unreadable chunk") for x in lines) == 2, lines
    assert any(x.startswith("[simulate] computed 2 of 5 chunks, reused 3") for x in lines), lines
    for stage in ("grid", "filter", "cluster"):
        assert any(x.startswith(f"[{stage}] unreadable cache entry") for x in lines), (stage, lines)
        assert f"[{stage}] computed" in [x.split(" (")[0] for x in lines], (stage, lines)
    assert "[analytic] reused" in [x.split(" (")[0] for x in lines]
    for name in ("outcomes.parquet", "successes.csv", "table2.csv", "analytic.csv"):
        assert (tmp_path / "out" / name).read_bytes() == (clean / "out" / name).read_bytes(), name

    lines = run_study(cache, tmp_path / "again")  # repaired: everything reused
    assert not any("unreadable" in x for x in lines) and any("computed 0 of 5" in x for x in lines), lines


# 5. A worker that crashes costs its chunk a retry; a design that crashes it twice is an engine_crash.

@pytest.mark.slow  # workers killed and started again
def test_crashing_worker_costs_a_retry_and_a_crashing_design_is_an_outcome(clean, tmp_path, monkeypatch):
    import numpy as np

    from pipeline.runs import simulate as simulate_stage
    from pipeline.sim.outcome import Outcome

    monkeypatch.setattr(simulate_stage, "simulate_chunk", crashing_chunk)
    lines = run_study(tmp_path / "cache", tmp_path / "out")
    outcomes = pd.read_parquet(tmp_path / "out" / "outcomes.parquet")
    reference = pd.read_parquet(clean / "out" / "outcomes.parquet")
    assert outcomes["design_id"].tolist() == reference["design_id"].tolist()
    crashed = outcomes["design_id"] == BAD_DESIGN
    row = outcomes[crashed].iloc[0]
    assert row["category"] == row["stop_reason"] == ENGINE_CRASH
    numeric = [f for f in Outcome.columns() if outcomes[f].dtype == np.float64 and f != "t_end"]
    assert row[numeric].isna().all() and not row["lifted_off"] and row["steps"] == 0
    pd.testing.assert_frame_equal(outcomes[~crashed].reset_index(drop=True),
                                  reference[reference["design_id"] != BAD_DESIGN].reset_index(drop=True),
                                  check_exact=True)
    assert any("a worker process died (TerminatedWorkerError, exit codes {SIGABRT(-6)}" in x for x in lines), lines
    assert any("crashed its worker 2 times: running its 20 designs one by one" in x for x in lines), lines
    assert any(f"design_id {BAD_DESIGN} crashed its worker 2 times: recorded as engine_crash" in x
               for x in lines), lines
    assert any("1 design(s) crashed their worker twice" in x for x in lines), lines
    assert len(list((tmp_path / "cache" / "chunks").glob("*/*.parquet"))) == 4  # the crashed chunk is not cached
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| engine_crash | 1 |" in report, report


# 6. Two sweeps at once on one cache do not corrupt it.

@pytest.mark.slow  # two processes at once; a corrupted entry, by default: test_corrupted_cache_entries_are_recomputed
def test_two_concurrent_sweeps_share_a_cache(clean, tmp_path):
    args = [*SMOKE, "executor.n_jobs=1", f"cache_dir={tmp_path / 'cache'}"]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        runs = list(pool.map(lambda k: cli(*args, f"hydra.run.dir={tmp_path / f'run{k}'}", cwd=tmp_path), (0, 1)))
    for run in runs:
        assert run.returncode == 0, run.stderr[-3000:]
        for warning in ("Unable to cache", "Exception while loading", "unreadable"):
            assert warning not in run.stderr + run.stdout, run.stderr[-3000:]
    for name in ("outcomes.parquet", "successes.csv", "table2.csv"):
        first = (tmp_path / "run0" / name).read_bytes()
        assert first == (tmp_path / "run1" / name).read_bytes() == (clean / "out" / name).read_bytes(), name
    assert len(list((tmp_path / "cache" / "chunks").glob("*/*.parquet"))) == 5
    assert not list((tmp_path / "cache").rglob("*.tmp"))  # no temporary file left behind


@pytest.mark.slow
def test_crashing_dask_worker_costs_a_retry_and_a_crashing_design_is_an_outcome(clean, tmp_path):
    pytest.importorskip("distributed")
    from pipeline.execution.runner import Runner
    from pipeline.sim.spec import run_spec

    cfg = study_config(tmp_path / "cache", "executor=dask", "executor.n_workers=2", "chunk_size=4")
    reference = pd.read_parquet(clean / "out" / "outcomes.parquet").iloc[36:48].reset_index(drop=True)
    lines: list[str] = []
    runner = Runner(cfg.cache_dir, cfg.executor, cfg.chunk_size, lines.append)
    designs = reference[["design_id", "x_h", "y_h", "x_k", "y_k"]]
    table = simulate(runner, "simulate", run_spec(cfg).sweep_key(), designs,
                            chunk_fn=crashing_chunk)
    crashed = table["design_id"] == BAD_DESIGN
    assert table.loc[crashed, "category"].tolist() == [ENGINE_CRASH]
    pd.testing.assert_frame_equal(table[~crashed].reset_index(drop=True),
                                  reference[reference["design_id"] != BAD_DESIGN].reset_index(drop=True))
    assert any("running its 4 designs one by one" in x for x in lines), lines
    assert any("computed 3 of 3 chunks" in x for x in lines), lines
