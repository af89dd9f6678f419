"""map_chunks: same results on every executor, a killed dask worker costs only its chunk, errors surface.

The chunk functions live at module level so worker processes (loky and dask spawn fresh interpreters)
can import them by reference.
"""

from __future__ import annotations

import functools
import json
import os
import random
import signal
import sys
import time

import numpy as np
import pandas as pd
import pytest

from pipeline.config import DesignConfig, ExecutorConfig, ExecutorKind, JumpConfig
from pipeline.execution.executor import map_chunks, worker_count
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from pipeline.studies.sweep.dag import STABILITY_CHUNK, spread_chunk
from tests.conftest import jump_config

try:
    import distributed
except ImportError:  # the local executor must work without the dask extra
    distributed = None
needs_dask = pytest.mark.skipif(distributed is None, reason="needs dask[distributed]: pip install .[dask]")

LOCAL2 = ExecutorConfig(kind=ExecutorKind.local, n_jobs=2)
LOCAL1 = ExecutorConfig(kind=ExecutorKind.local, n_jobs=1)


def make_chunks(n: int, size: int = 200) -> list[pd.DataFrame]:
    """DataFrame chunks over 1 kB: exactly what joblib's dask backend would scatter (pipeline.execution.executor)."""
    return [pd.DataFrame({"x": np.linspace(0.1, 3.0, size) + k}) for k in range(n)]


def work(chunk: pd.DataFrame, delay: float = 0.0, fail_at: float | None = None) -> pd.DataFrame:
    """Deterministic, float-heavy (no BLAS, whose threading could reorder sums) and optionally slow."""
    if delay:
        time.sleep(delay)
    x = chunk["x"].to_numpy()
    if fail_at is not None and x[0] == fail_at:
        raise ValueError(f"bad chunk starting at x={x[0]}")
    y = np.cumsum(np.sin(x) * np.exp(-x / 7.0)) / np.sqrt(x)
    return pd.DataFrame({"x": x, "y": y, "z": np.tanh(y) ** 3})


def jump_rows(cfg: JumpConfig, designs: list[DesignConfig]) -> list[dict]:
    """The real chunk function: one Jumper (one pybullet client) per chunk, in the worker."""
    jumper = Jumper(run_spec(cfg))
    try:
        return [jumper.run(d)[0].as_row() for d in designs]
    finally:
        jumper.close()


def run(fn, chunks, cfg: ExecutorConfig) -> tuple[list, list[int]]:
    seen: list[int] = []
    results = map_chunks(fn, chunks, cfg, on_result=lambda i, _r: seen.append(i))
    return results, seen


def assert_same(frames: list[pd.DataFrame], reference: list[pd.DataFrame]) -> None:
    assert len(frames) == len(reference)
    for got, want in zip(frames, reference, strict=True):
        assert got.equals(want)
        assert got.to_numpy().tobytes() == want.to_numpy().tobytes()  # bit for bit


@pytest.fixture(scope="module")
def cluster():
    """A loopback cluster shared by the tests that attach via `executor.address`."""
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  host="127.0.0.1") as c:
        yield c


@pytest.mark.slow  # a private cluster in a session; local and dask agree by default: tests/test_sweep.py
@needs_dask
def test_local_pool_serial_and_dask_agree(capsys):
    """The same results everywhere; in a session (what every entry point opens) two maps on dask share one
    private LocalCluster, started and announced once, and closed when the session ends."""
    from pipeline.execution import executor

    chunks = make_chunks(6)
    reference = [work(c) for c in chunks]
    dask_cfg = ExecutorConfig(kind=ExecutorKind.dask, n_workers=2, threads_per_worker=1)  # private LocalCluster
    with executor.session():
        for cfg in (LOCAL2, LOCAL1, dask_cfg, dask_cfg):
            results, seen = run(work, chunks, cfg)
            assert_same(results, reference)
            assert sorted(seen) == list(range(len(chunks))), cfg
        (client,) = executor._session.clients.values()
    assert client.status == "closed" and executor._session is None
    assert capsys.readouterr().err.count("dask dashboard: ") == 1


def test_empty_and_single_chunk():
    assert map_chunks(work, [], LOCAL2) == []
    chunk = make_chunks(1)
    results, seen = run(work, chunk, LOCAL2)  # in-process, no pool
    assert_same(results, [work(chunk[0])])
    assert seen == [0]


@pytest.mark.slow  # a cluster of its own and a worker restarted
@needs_dask
def test_killed_dask_worker_costs_only_its_chunk():
    chunks = make_chunks(10)
    fn = functools.partial(work, delay=0.5)
    reference = [work(c) for c in chunks]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  host="127.0.0.1") as cluster, distributed.Client(cluster) as client:
        victim = next(iter(client.run(os.getpid).values()))
        seen: list[int] = []

        def on_result(index: int, _result: pd.DataFrame) -> None:
            if not seen:  # the other worker is mid-chunk and both hold queued chunks
                os.kill(victim, signal.SIGKILL)
            seen.append(index)

        cfg = ExecutorConfig(kind=ExecutorKind.dask, address=cluster.scheduler_address)
        results = map_chunks(fn, chunks, cfg, on_result=on_result)
        assert_same(results, reference)
        assert sorted(seen) == list(range(len(chunks)))  # every chunk exactly once
        client.wait_for_workers(2, timeout=30)  # the nanny restarted the killed worker
        assert victim not in client.run(os.getpid).values()


@needs_dask
@pytest.mark.parametrize("where", ["serial", "loky", "dask"])
def test_exception_in_fn_reaches_caller(where, request):
    chunks = make_chunks(4)
    if where == "dask":
        cfg = ExecutorConfig(kind=ExecutorKind.dask, address=request.getfixturevalue("cluster").scheduler_address)
    else:
        cfg = LOCAL1 if where == "serial" else LOCAL2
    fn = functools.partial(work, fail_at=chunks[2]["x"].iloc[0])
    with pytest.raises(ValueError, match="bad chunk starting at x=2.1"):
        map_chunks(fn, chunks, cfg)


def test_exception_in_on_result_stops_the_pool():
    raised: list[float] = []

    def on_result(_index: int, _result: pd.DataFrame) -> None:
        raised.append(time.perf_counter())
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):  # 15 chunks (3.5 s of work on 2 workers) are left
        map_chunks(functools.partial(work, delay=0.5), make_chunks(16), LOCAL2, on_result=on_result)
    assert len(raised) == 1
    assert time.perf_counter() - raised[0] < 1.0  # aborted, did not drain the pool


def test_missing_dask_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ImportError, match=r"pip install \.\[dask\]"):
        map_chunks(work, make_chunks(2), ExecutorConfig(kind=ExecutorKind.dask))


@pytest.mark.slow  # a cluster; real chunks agree on local and dask by default: tests/test_sweep.py
@needs_dask
def test_jump_rows_local_and_dask_agree(cluster):
    rng = random.Random(7)
    axis = [i * 1.5 for i in range(21)]
    designs = [DesignConfig(rng.choice(axis), -125 + rng.choice(axis), -15 + rng.choice(axis),
                            -238.75 + rng.choice(axis)) for _ in range(6)]
    designs[0] = DesignConfig(25.7, -102.5, -5.6, -217.85)  # Table 2, cluster 1
    chunks = [designs[i:i + 3] for i in range(0, len(designs), 3)]  # two chunks: both local workers busy
    fn = functools.partial(jump_rows, jump_config())
    serial = json.dumps(map_chunks(fn, chunks, LOCAL1))
    assert json.dumps(map_chunks(fn, chunks, LOCAL2)) == serial
    assert json.dumps(map_chunks(fn, chunks, ExecutorConfig(kind=ExecutorKind.dask,
                                                            address=cluster.scheduler_address))) == serial


def test_worker_count_follows_the_executor(monkeypatch):
    """Chunks that run at once: joblib's n_jobs semantics (-1 all cores, -2 all but one), dask's LocalCluster."""
    import joblib

    monkeypatch.setattr(joblib, "cpu_count", lambda: 8)
    assert worker_count(ExecutorConfig(n_jobs=-1)) == 8
    assert worker_count(ExecutorConfig(n_jobs=-2)) == 7
    assert worker_count(ExecutorConfig(n_jobs=-20)) == 1
    assert worker_count(ExecutorConfig(n_jobs=3)) == 3
    assert worker_count(ExecutorConfig(kind=ExecutorKind.dask, n_workers=3, threads_per_worker=2)) == 6


def test_spread_chunk_balances_and_stays_in_bounds():
    assert spread_chunk(100, 2, 1000) == STABILITY_CHUNK  # few designs: the smallest chunk
    size = spread_chunk(3139, 2, 1000)
    assert -(-3139 // size) == 16  # 8 chunks per worker
    assert spread_chunk(10**6, 2, 1000) == 1000  # never above the configured chunk size


@needs_dask
def test_search_ensembles_local_and_dask_agree(cluster):
    """A search's ensemble runs (`pipeline.optimize`'s map) give the same categories, heights and margins, bit
    for bit, on the local pool and on dask."""
    from dataclasses import replace

    from omegaconf import OmegaConf

    from pipeline.cli import compose_config
    from pipeline.studies.optimize.search import CHUNK_RUNS, run_ensembles

    cfg = OmegaConf.to_object(compose_config("optimize", []))
    work = [(run_spec(cfg), 0, CHUNK_RUNS + 2)]  # two chunks
    local = run_ensembles(replace(cfg, executor=LOCAL2), work, cfg.robust)
    dask = run_ensembles(replace(cfg, executor=ExecutorConfig(kind=ExecutorKind.dask,
                                                              address=cluster.scheduler_address)), work, cfg.robust)
    for (c1, h1, m1), (c2, h2, m2) in zip(local, dask, strict=True):
        assert c1 == c2 and h1.tobytes() == h2.tobytes() and m1.tobytes() == m2.tobytes()
