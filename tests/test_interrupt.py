"""Ctrl-C is one line (what is stored, the command that resumes) and exit status 130, not a traceback;
the workers go with it, and the same command resumes from the stored chunks; a search killed with -9 asks
its interrupted trials again."""

from __future__ import annotations

import contextlib
import os
import re
import shlex
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest

from tests.conftest import ONE_ENGINE_STUDY

ROOT = Path(__file__).resolve().parents[1]
# 2401 designs in 49 chunks of 49: long enough to interrupt, each chunk well under a second.
SWEEP = ["grid=smoke", "grid.step=5", "chunk_size=49", "executor.n_jobs=2", "replay.enabled=false",
         "stability.factors=[]"]


def _default_ctrl_c() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt(module: str, args: list[str], cwd: Path, ready, timeout: float = 90,
              path: tuple[Path, ...] = (), kill: bool = False) -> tuple[int, str, str, int]:
    """Start `python -m module args` (`path` first on its import path) in its own process group, wait until
    ready(stderr, cwd), then send SIGINT to the whole group, as Ctrl-C in a terminal does (workers included),
    or with `kill` SIGTERM to the entry point's process alone, as `kill <pid>` does."""
    out, err = cwd / "stdout.txt", cwd / "stderr.txt"
    with out.open("w") as fo, err.open("w") as fe:
        # SIGINT back to its default in the child, as in a terminal: a runner that starts the tests in the
        # background (nohup, `&` in a script) hands them SIGINT ignored, and the child would inherit that
        proc = subprocess.Popen([sys.executable, "-m", module, *args], cwd=cwd, stdout=fo, stderr=fe,
                                env={**os.environ, "PYTHONPATH": os.pathsep.join(map(str, (*path, ROOT)))},
                                start_new_session=True,
                                preexec_fn=_default_ctrl_c)
        try:
            deadline = time.monotonic() + timeout
            while not ready(err.read_text(), cwd):
                assert proc.poll() is None, f"finished before it could be interrupted: {err.read_text()[-2000:]}"
                assert time.monotonic() < deadline, "never became ready"
                time.sleep(0.05)
            if kill:
                proc.terminate()
            else:
                os.killpg(proc.pid, signal.SIGINT)
            code = proc.wait(timeout=180)  # the pool's shutdown can take long on a loaded machine
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
    return code, out.read_text(), err.read_text(), proc.pid


def group_alive(pgid: int, wait: float = 5.0) -> bool:
    """Whether any process of the group (the entry point's workers) still runs after `wait` seconds."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return False
        time.sleep(0.1)
    return True


def interruption_lines(text: str) -> list[str]:
    return [line for line in text.replace("\r", "\n").splitlines() if "interrupt" in line.lower()]


def ctrl_c_a_sweep(tmp_path: Path, args: list[str]) -> int:
    """Ctrl-C a sweep once two chunks are stored: its one line checked, no worker left; the chunks on disk."""
    def two_chunks_stored(_: str, cwd: Path) -> bool:
        return len(list((cwd / "cache" / "chunks").glob("*/*.parquet"))) >= 2

    code, out, err, pgid = interrupt("pipeline", args, tmp_path, two_chunks_stored)
    assert code == 130, err[-3000:]
    assert "Traceback" not in err + out
    lines = interruption_lines(err + out)
    assert len(lines) == 1, lines
    match = re.fullmatch(r"interrupted: \[simulate\] (\d+) of 49 chunks \(([\d,]+) of 2,401 designs\) are stored in "
                         r"cache/chunks; the same command resumes from there: \S*python\S* -m pipeline (.*)", lines[0])
    assert match, lines[0]
    stored = int(match.group(1))
    on_disk = len(list((tmp_path / "cache" / "chunks").glob("*/*.parquet")))
    assert stored >= 1 and on_disk - stored in (0, 1)  # Ctrl-C may land between a chunk's rename and its count
    assert int(match.group(2).replace(",", "")) == 49 * stored
    assert match.group(3) == shlex.join(args)  # quoted for the shell
    assert not group_alive(pgid)  # the loky workers are gone too
    return on_disk


def test_ctrl_c_on_a_sweep_is_one_line_naming_what_is_stored(tmp_path):
    ctrl_c_a_sweep(tmp_path, [*SWEEP, "cache_dir=cache", "hydra.run.dir=out"])


@pytest.mark.slow  # a second sweep process after the first; resuming from stored chunks by default: tests/test_sweep.py
def test_the_same_command_resumes_a_sweep_stopped_by_ctrl_c(tmp_path):
    args = [*SWEEP, "cache_dir=cache", "hydra.run.dir=out"]
    on_disk = ctrl_c_a_sweep(tmp_path, args)

    def one_more_chunk(_: str, cwd: Path) -> bool:  # the workers have started (see the note on Ctrl-C in
        return len(list((cwd / "cache" / "chunks").glob("*/*.parquet"))) > on_disk  # docs/guarantees.md)

    code, out, err, pgid = interrupt("pipeline", args, tmp_path, one_more_chunk)  # the same command again
    assert code == 130 and "Traceback" not in err and not group_alive(pgid)
    first_bar = re.search(r"simulate:\s+\d+%\|[^|]*\|\s*(\d+)/2401", err)
    assert first_bar and int(first_bar.group(1)) >= 49 * on_disk, err[-2000:]  # starts from the stored chunks
    again = re.search(r"\] (\d+) of 49 chunks", interruption_lines(err)[0])
    assert again and int(again.group(1)) >= on_disk


def test_a_ctrl_c_a_library_turned_into_its_own_error_is_still_one_line(tmp_path, monkeypatch, capsys):
    """A library that catches a Ctrl-C inside its call and raises its own error from it (Optuna's storage in a
    commit): the entry point still ends with the one line and exit status 130, not Hydra's crash report."""
    from pipeline import cli

    def task(_cfg: object) -> None:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as err:
            raise RuntimeError("An exception is raised during the commit.") from err

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["pipeline.jump", "sim=mujoco"])
    with pytest.raises(SystemExit) as stopped:
        cli.run("jump", task, writes_run_dir=False)
    err = capsys.readouterr().err
    assert stopped.value.code == 130 and "Traceback" not in err and "Error executing job" not in err, err
    assert interruption_lines(err) == [err.strip()] and err.startswith("interrupted: nothing was stored; "), err


def test_a_ctrl_c_python_drops_in_a_finalizer_is_raised_at_the_next_chunk(monkeypatch, capsys):
    """Python prints and drops a Ctrl-C that lands in a finalizer or weakref callback (Optuna's storage runs them
    all through a search): the entry points keep it, print nothing, and raise it as the next chunk arrives."""
    import gc

    from pipeline.config import ExecutorConfig
    from pipeline.execution.executor import map_chunks
    from pipeline.execution.interrupts import keep_lost_interrupts

    class Finalized:
        def __del__(self) -> None:
            raise KeyboardInterrupt

    monkeypatch.setattr(sys, "unraisablehook", sys.unraisablehook)  # put back after the test
    keep_lost_interrupts()
    Finalized()
    gc.collect()
    assert capsys.readouterr().err == ""
    with pytest.raises(KeyboardInterrupt):
        map_chunks(abs, [-1, -2, -3], ExecutorConfig(n_jobs=1))
    assert map_chunks(abs, [-1, -2], ExecutorConfig(n_jobs=1)) == [1, 2]  # raised once


def test_ctrl_c_on_one_jump_is_one_line(tmp_path):
    # a robot that lands and stands, required to stand for minutes: still running when hit
    args = ["+optimized=best", "sim.early_stop=false", "sim.max_time=600", "outcome.settle_time=500"]
    started = time.monotonic()  # the jump prints nothing until it ends: interrupt it well inside its run
    code, out, err, _ = interrupt("pipeline.jump", args, tmp_path, lambda text, _: time.monotonic() - started > 4)
    assert code == 130 and "Traceback" not in err + out, err
    lines = interruption_lines(err)
    assert len(lines) == 1 and lines[0].startswith("interrupted: nothing was stored; run it again with: "), lines
    assert lines[0].endswith(" -m pipeline.jump " + " ".join(args))


# Every Python process of the test imports this at start-up (site); a loky worker then takes seconds,
# as a worker on a loaded machine can take to import its modules before its initializer runs.
SLOW_WORKER_START = '''
import sys
import time

if "popen_loky_posix" in " ".join(sys.orig_argv):
    print("worker importing", file=sys.stderr, flush=True)
    time.sleep(4)
'''
POOL = '''
import sys

from pipeline.config import ExecutorConfig
from pipeline.execution.executor import map_chunks

try:
    map_chunks(abs, [-1, -2, -3, -4], ExecutorConfig(n_jobs=2))
except KeyboardInterrupt:
    print("interrupted", file=sys.stderr)
    sys.exit(130)
'''


def test_ctrl_c_while_the_workers_start_prints_no_worker_traceback(tmp_path):
    """Ctrl-C reaches the workers too; one still starting holds it back until its initializer ignores it,
    instead of printing the traceback of the import it was in."""
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(SLOW_WORKER_START)
    (tmp_path / "pool.py").write_text(POOL)

    def both_starting(text: str, _: Path) -> bool:
        return text.count("worker importing") == 2

    code, _, err, pgid = interrupt("pool", [], tmp_path, both_starting, path=(tmp_path / "site",))
    assert code == 130 and not group_alive(pgid, wait=15)  # the workers are gone: their output is all there
    err = (tmp_path / "stderr.txt").read_text()
    assert "Traceback" not in err and "KeyboardInterrupt" not in err and "Fatal" not in err, err
    assert sorted(err.splitlines()) == ["interrupted", "worker importing", "worker importing"], err


@pytest.mark.slow  # a sweep as a process; Ctrl-C on one, by default: above
def test_a_kill_stops_a_sweep_as_ctrl_c_does_and_takes_its_workers_with_it(tmp_path):
    """SIGTERM to the entry point alone (its workers are not signalled): one line, exit status 143, the stored
    chunks named, and no worker left running."""
    args = [*SWEEP, "cache_dir=cache", "hydra.run.dir=out"]

    def one_chunk_stored(_: str, cwd: Path) -> bool:
        return len(list((cwd / "cache" / "chunks").glob("*/*.parquet"))) >= 1

    code, out, err, pgid = interrupt("pipeline", args, tmp_path, one_chunk_stored, kill=True)
    assert code == 143 and "Traceback" not in err + out, err[-3000:]
    lines = interruption_lines(err + out)
    assert len(lines) == 1 and " chunks (" in lines[0] and "the same command resumes from there" in lines[0], lines
    assert not group_alive(pgid)  # the loky workers are gone too


SEARCH = ["optimize.rungs=[4,8]", "optimize.batch=4", "robust=quick", "optimize.top=1", "optimize.final_runs=8",
          "optimize.verify=[]", "robust.tolerance_runs=2", "optimize.recordings=0", "hydra.run.dir=run",
          *ONE_ENGINE_STUDY]


def ctrl_c_a_search(tmp_path: Path) -> int:
    """Ctrl-C a long search once a batch of trials is done: its one line checked, the trials it says it kept."""
    args = ["optimize.trials=400", *SEARCH]
    code, out, err, _ = interrupt("pipeline.optimize", args, tmp_path,
                                  lambda _, cwd: "trials," in (cwd / "stdout.txt").read_text())
    assert code == 130 and "Traceback" not in err + out, err
    lines = interruption_lines(err)
    assert len(lines) == 1 and f" finished trials are stored in {tmp_path / 'run' / 'optimize.db'}" in lines[0], lines
    assert lines[0].endswith(" -m pipeline.optimize " + shlex.join(args)), lines
    return int(lines[0].removeprefix("interrupted: ").split()[0])


@pytest.mark.slow  # a search as a process; its one line by default: tests/test_optimize.py, a Ctrl-C in a commit
def test_ctrl_c_in_a_search_is_one_line_and_keeps_its_trials(tmp_path):
    kept = ctrl_c_a_search(tmp_path)
    study = optuna.load_study(study_name="optimize", storage=f"sqlite:///{tmp_path / 'run' / 'optimize.db'}")
    done = [t for t in study.trials if t.state.is_finished()]
    assert kept >= 4 and len(done) == kept  # what the line says is what the next run finds


@pytest.mark.slow  # a whole small search after the interrupted one; the resuming itself: tests/test_optimize.py
def test_the_same_command_resumes_a_search_stopped_by_ctrl_c(tmp_path):
    kept = ctrl_c_a_search(tmp_path)
    again = subprocess.run([sys.executable, "-m", "pipeline.optimize", f"optimize.trials={kept + 4}", *SEARCH],
                           capture_output=True, text=True, cwd=tmp_path, timeout=300,
                           env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert again.returncode == 0, again.stderr[-2000:]
    assert f"resuming optimize at {kept} of {kept + 4} trials" in again.stdout
    assert (tmp_path / "run" / "optimize.md").exists()


@pytest.mark.slow  # two processes, 15 s; tests/test_optimize.py checks the storage such a kill leaves in seconds
def test_kill_9_inside_the_first_batch_of_a_search_still_evaluates_the_configured_robot(tmp_path):
    args = ["optimize.trials=4", "optimize.rungs=[4,8]", "optimize.batch=4", "robust=quick", "optimize.top=1",
            "optimize.final_runs=4", "optimize.verify=[]", "robust.tolerance_runs=2", "optimize.recordings=0",
            "executor.n_jobs=1", "hydra.run.dir=run", *ONE_ENGINE_STUDY]
    db = tmp_path / "run" / "optimize.db"

    def first_batch_running() -> bool:
        if not db.exists():
            return False
        with contextlib.closing(sqlite3.connect(db, timeout=5)) as con:
            try:
                return con.execute("SELECT count(*) FROM trials WHERE state = 'RUNNING'").fetchone()[0] == 4
            except sqlite3.OperationalError:  # the tables are not made yet
                return False

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "pipeline.optimize", *args], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while not first_batch_running():
            assert proc.poll() is None and time.monotonic() < deadline, "never reached its first batch"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    again = subprocess.run([sys.executable, "-m", "pipeline.optimize", *args], capture_output=True, text=True,
                           cwd=tmp_path, timeout=300, env=env)
    assert again.returncode == 0, again.stderr[-2000:]
    assert ("optimize: 4 trial(s) of an interrupted run (0, 1, 2, 3) marked FAIL; asked again with their own "
            "parameters as trials 4, 5, 6, 7") in again.stdout
    study = optuna.load_study(study_name="optimize", storage=f"sqlite:///{db}")
    first, retried = study.trials[0], study.trials[4]
    assert first.state == optuna.trial.TrialState.FAIL and retried.params == first.params
    assert retried.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    assert retried.params["y_h"] == pytest.approx(30.0)  # the configured robot (tests/test_optimize.py)
