"""Stage 2: the one-design simulation over a table of designs, as a chunked job of the runner.

`simulate_chunk` is what a worker process runs. It keeps one `Jumper` (one engine) per process and
configuration, reused across the chunks the process receives: building an engine costs milliseconds,
a design a few. A chunk goes to `Jumper.run_many` whole, so an engine that runs the wire natively
simulates its designs side by side. `simulation` describes the job to the runner: its code version
(this module, what it imports, the selected engine), its key (the config slice the results depend
on) and the `engine_crash` rows of a design that crashed its worker twice.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from dataclasses import asdict

import joblib
import pandas as pd

from pipeline.config import DesignConfig, JumpConfig
from pipeline.model.design import PARAMETERS
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import ENGINE_CRASH, SUCCESS, Outcome
from pipeline.study.cache import changed_sources, code_version
from pipeline.study.runner import ChunkJob, Runner

_local = threading.local()  # one client per thread: dask workers may run several threads
ChunkFn = Callable[[JumpConfig, pd.DataFrame], pd.DataFrame]


def process_jumper(cfg: JumpConfig) -> Jumper:
    """This process's (thread's) Jumper for `cfg`, kept across the chunks it receives."""
    key = joblib.hash(cfg)
    cached = getattr(_local, "jumper", None)
    if cached is None or cached[0] != key:
        if cached is not None:
            cached[1].close()
        _local.jumper = (key, Jumper(cfg))
    return _local.jumper[1]


def simulate_chunk(cfg: JumpConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """Outcome rows (every `Outcome` field) for the designs, keyed by design_id and coordinates."""
    chunk = [DesignConfig(*(float(getattr(row, p)) for p in PARAMETERS)) for row in designs.itertuples(index=False)]
    rows = [outcome.as_row() for outcome, _ in process_jumper(cfg).run_many(chunk)]
    table = pd.DataFrame(rows, columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)


def crash_rows(designs: pd.DataFrame) -> pd.DataFrame:
    """What `simulate_chunk` would have returned, with every design an `engine_crash` (all NaN)."""
    row = Outcome.not_simulated(ENGINE_CRASH, ENGINE_CRASH).as_row()
    table = pd.DataFrame([row] * len(designs), columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)


def simulation_key(cfg: JumpConfig) -> dict:
    """The config as a simulation depends on it: the other engines' settings blocks left out, so
    tuning MuJoCo does not invalidate pybullet results."""
    data = asdict(cfg)
    for engine in ("mujoco", "ode"):
        if cfg.sim.engine != engine:
            data["sim"].pop(engine, None)
    return data


def _successes(table: pd.DataFrame) -> int:
    return int((table["category"] == SUCCESS).sum())


def _crashes(table: pd.DataFrame) -> int:
    return int((table["category"] == ENGINE_CRASH).sum())


def simulation(cfg: JumpConfig, chunk_fn: ChunkFn | None = None) -> ChunkJob:
    """The runner's job for simulating designs under `cfg`. A stand-in `chunk_fn` (tests) is part of
    the code version, so its results never mix with the real ones."""
    fn = simulate_chunk if chunk_fn is None else chunk_fn
    engine = str(cfg.sim.engine)
    version = code_version(__name__, engine)
    if fn is not simulate_chunk:
        version = joblib.hash((version, fn))  # by reference: module and name (and a partial's args)
    return ChunkJob(fn=functools.partial(fn, cfg), version=version, key=simulation_key(cfg),
                    columns=Outcome.columns(), crashed=crash_rows, crashed_label=ENGINE_CRASH,
                    count=_successes, count_label="successes", crashes=_crashes, unit="design",
                    changed=functools.partial(changed_sources, __name__, engine))


def simulate(runner: Runner, name: str, cfg: JumpConfig, designs: pd.DataFrame, chunk_fn: ChunkFn | None = None,
             chunk_size: int | None = None) -> pd.DataFrame:
    """The outcome table of `designs` under `cfg`, through the runner's cached, parallel chunks."""
    return runner.map(name, simulation(cfg, chunk_fn), designs, chunk_size)
