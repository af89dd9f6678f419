"""Stage: one jump per design over a table of designs, as a chunked job of the runner.

`simulate_chunk` is what a worker process runs: one `Jumper` per process and run specification, kept
across its chunks (an engine costs milliseconds to build, a design a few), a chunk simulated whole so an
engine that runs the wire natively runs its designs side by side. `simulation` describes the job: its
code version, its key (`RunSpec.sweep_key`) and the rows of a design that crashed its worker twice.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable

import joblib
import pandas as pd

from pipeline.execution.cache import changed_sources, code_version
from pipeline.execution.runner import ChunkJob, Runner
from pipeline.model.design import design_of
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import ENGINE_CRASH, SUCCESS, Outcome
from pipeline.sim.spec import RunSpec

_local = threading.local()  # one Jumper per thread: dask workers may run several threads
ChunkFn = Callable[[RunSpec, pd.DataFrame], pd.DataFrame]


def process_jumper(spec: RunSpec) -> Jumper:
    """This process's (thread's) Jumper for `spec`'s sweep, kept across the chunks it receives."""
    key = joblib.hash(spec.sweep_key())
    cached = getattr(_local, "jumper", None)
    if cached is None or cached[0] != key:
        if cached is not None:
            cached[1].close()
        _local.jumper = (key, Jumper(spec))
    return _local.jumper[1]


def designs_of(table: pd.DataFrame) -> list:
    return [design_of(row) for row in table.itertuples(index=False)]


def simulate_chunk(spec: RunSpec, designs: pd.DataFrame) -> pd.DataFrame:
    """Outcome rows (every `Outcome` field) for the designs, keyed by design_id and coordinates."""
    rows = [outcome.as_row() for outcome, _ in process_jumper(spec).run_many(designs_of(designs))]
    table = pd.DataFrame(rows, columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)


def crash_rows(designs: pd.DataFrame) -> pd.DataFrame:
    """What `simulate_chunk` would have returned, with every design an `engine_crash` (all NaN)."""
    row = Outcome.not_simulated(ENGINE_CRASH, ENGINE_CRASH).as_row()
    table = pd.DataFrame([row] * len(designs), columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)


def _successes(table: pd.DataFrame) -> int:
    return int((table["category"] == SUCCESS).sum())


def _crashes(table: pd.DataFrame) -> int:
    return int((table["category"] == ENGINE_CRASH).sum())


def simulation(spec: RunSpec, chunk_fn: ChunkFn | None = None) -> ChunkJob:
    """The runner's job for simulating designs under `spec`. A stand-in `chunk_fn` (tests) is part of
    the code version, so its results never mix with the real ones."""
    fn = simulate_chunk if chunk_fn is None else chunk_fn
    engine = str(spec.physics.engine)
    version = code_version(__name__, engine)
    if fn is not simulate_chunk:
        version = joblib.hash((version, fn))  # by reference: module and name (and a partial's args)
    return ChunkJob(fn=functools.partial(fn, spec), version=version, key=spec.sweep_key(),
                    columns=Outcome.columns(), crashed=crash_rows, crashed_label=ENGINE_CRASH,
                    count=_successes, count_label="successes", crashes=_crashes, unit="design",
                    changed=functools.partial(changed_sources, __name__, engine))


def simulate(runner: Runner, name: str, spec: RunSpec, designs: pd.DataFrame, chunk_fn: ChunkFn | None = None,
             chunk_size: int | None = None) -> pd.DataFrame:
    """The outcome table of `designs` under `spec`, through the runner's cached, parallel chunks."""
    return runner.map(name, simulation(spec, chunk_fn), designs, chunk_size)
