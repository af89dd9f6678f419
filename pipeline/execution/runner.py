"""The cached runner: each stage's result is keyed by its code version, its inputs and (for chunked stages)
its chunk; the runner knows nothing of what the stages compute.

Stages run in the client through `joblib.Memory`; chunked stages (`ChunkJob`) run in parallel through
`pipeline.execution.executor` and are stored per chunk (`pipeline.execution.chunks`), so an interrupted run
resumes with every finished chunk. Faults lose nothing: an unreadable cache entry is recomputed; a worker
that dies costs its chunks a retry (alone if the pool cannot tell which killed it), a chunk that kills its
worker twice runs row by row, a row that does is recorded as the job's `crashed` rows (not cached); a
source file edited during a run stops it (`SourceChanged`) before a result of uncertain code is stored.
"""

from __future__ import annotations

import io
import pickle
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import pandas as pd
from tqdm import tqdm

from pipeline.config import ExecutorConfig
from pipeline.execution.cache import code_version
from pipeline.execution.chunks import ChunkStore
from pipeline.execution.executor import WorkerCrashed, map_chunks

MAX_DEATHS = 2  # worker deaths a task may cause before it is split (chunk) or recorded (row)
MAX_BLIND_CRASHES = 3  # crashes nobody can be blamed for before every task runs alone


class SourceChanged(RuntimeError):
    """A file that a job's code version hashed changed on disk during the run."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a chunked stage; its message says how much of the stage is stored (the entry
    point prints it as its one line)."""


@dataclass(frozen=True)
class ChunkJob:
    """A table processed chunk by chunk in worker processes, as the runner needs to know it.

    `fn(chunk)` returns the chunk's input columns followed by `columns`; `key` identifies the job's
    configuration and `version` its code; `crashed(chunk)` gives the rows of input rows that crashed
    their worker twice; `count(table)` is the figure the progress bar shows (`count_label`);
    `changed()` lists the job's source files that changed on disk since `version` was taken; a chunk
    holding `crashes` is not cached."""

    fn: Callable[[pd.DataFrame], pd.DataFrame]
    version: str
    key: object
    columns: Sequence[str]
    crashed: Callable[[pd.DataFrame], pd.DataFrame]
    crashed_label: str
    count: Callable[[pd.DataFrame], int]
    count_label: str
    changed: Callable[[], list[str]]
    crashes: Callable[[pd.DataFrame], int]  # rows of a finished chunk that are `crashed` rows: not cached
    unit: str = "row"  # what a row is, for the progress bar


@dataclass(frozen=True)
class Stage:
    """One declared step of a study: `fn(*inputs)` cached under `name`; an input names a study value
    (a config slice) or an earlier stage. A `chunked` stage's fn returns (ChunkJob, table, chunk_size)."""

    name: str
    fn: Callable[..., Any]
    inputs: tuple[str, ...]
    chunked: bool = False


def _run_stage_checked(version: str, fn: Callable[..., Any], *args: Any) -> tuple[str, Any]:
    """What joblib.Memory caches: `version` is in the arguments, so code edits invalidate; the result
    is stored with its hash, so a corrupted entry that still unpickles is caught on loading. The hash is
    taken of the result as loading will see it (a pickle round trip consolidates pandas' blocks, which
    changes joblib.hash of an unconsolidated DataFrame)."""
    result = pickle.loads(pickle.dumps(fn(*args), protocol=pickle.HIGHEST_PROTOCOL))
    return joblib.hash(result), result


def _round_trip(table: pd.DataFrame) -> pd.DataFrame:
    """The table as the chunk store would give it back (same dtypes as a cached chunk)."""
    return pd.read_parquet(io.BytesIO(table.to_parquet(index=False)))


def _describe(err: BaseException) -> str:
    text = str(err).strip()
    return f"{type(err).__name__}: {text.splitlines()[0][:200]}" if text else type(err).__name__


class Runner:
    def __init__(self, cache_dir: str | Path, executor: ExecutorConfig, chunk_size: int, log=print):
        root = Path(cache_dir)
        self.memory = joblib.Memory(root / "stages", verbose=0)
        self.chunks = ChunkStore(root / "chunks", log)
        self.executor = executor
        self.chunk_size = chunk_size
        self.log = log
        self.timings: dict[str, float] = {}

    def stage(self, name: str, fn: Callable[..., Any], *args: Any) -> Any:
        version = code_version(fn.__module__)
        cached = self.memory.cache(_run_stage_checked)
        start = time.perf_counter()
        status = "computed"
        if cached.check_call_in_cache(version, fn, *args):
            entry = cached.call_and_shelve(version, fn, *args)
            try:
                digest, result = entry.get()
                if joblib.hash(result) != digest:
                    raise ValueError("content does not match the hash stored with it")
                status = "reused"
            except Exception as err:  # truncated, corrupted, or cleared meanwhile: never trust it
                self.log(f"[{name}] unreadable cache entry ({_describe(err)}): recomputing")
                entry.clear()
        if status == "computed":
            _, result = cached(version, fn, *args)
        self.timings[name] = time.perf_counter() - start
        self.log(f"[{name}] {status} ({self.timings[name]:.1f} s)")
        return result

    def map(self, name: str, job: ChunkJob, table: pd.DataFrame, chunk_size: int | None = None) -> pd.DataFrame:
        """`job.fn` over `table` chunk by chunk, in parallel, with progress and resume."""
        start = time.perf_counter()
        n = len(table)
        if n == 0:
            self.log(f"[{name}] nothing to do (no {job.unit}s)")
            return pd.DataFrame(columns=[*table.columns, *job.columns])
        size = chunk_size or self.chunk_size
        parts = [table.iloc[i:i + size] for i in range(0, n, size)]
        keys = [joblib.hash((job.version, job.key, part.to_numpy())) for part in parts]
        results: list[pd.DataFrame | None] = [self._load_chunk(name, job, key, part)
                                              for key, part in zip(keys, parts, strict=True)]
        todo = [i for i, r in enumerate(results) if r is None]
        done = n - sum(len(parts[i]) for i in todo)
        counted = sum(job.count(r) for r in results if r is not None)
        crashed = 0
        if todo:
            self._check_sources(job)  # workers import the job's code now: is it still the hashed one?
            bar = tqdm(total=n, initial=done, unit=job.unit, desc=name, file=sys.stderr, smoothing=0.05,
                       dynamic_ncols=True, mininterval=1.0)
            bar.set_postfix({job.count_label: counted})

            def on_rows(rows: pd.DataFrame) -> None:
                nonlocal counted
                counted += job.count(rows)
                bar.update(len(rows))
                bar.set_postfix({job.count_label: counted})

            stored = [len(parts) - len(todo), done]  # chunks, rows in the cache

            def on_chunk(i: int, chunk: pd.DataFrame) -> None:
                nonlocal crashed
                self._check_sources(job)  # before storing: was this computed by the hashed code?
                lost = job.crashes(chunk)
                if lost:  # not cached: a later run tries these rows again
                    crashed += lost
                    results[i] = _round_trip(chunk)
                    return
                self.chunks.save(keys[i], chunk)
                stored[0] += 1
                stored[1] += len(chunk)
                results[i] = self.chunks.load(keys[i])  # as a re-run will see it: same dtypes, same hashes
                if results[i] is None:
                    raise OSError(f"chunk {self.chunks.path(keys[i])} did not read back after writing it")

            try:
                self._run_chunks(name, job, parts, todo, on_chunk, on_rows)
            except KeyboardInterrupt as err:
                raise Interrupted(f"[{name}] {stored[0]} of {len(parts)} chunks ({stored[1]:,} of {n:,} {job.unit}s) "
                                  f"are stored in {self.chunks.root}") from err
            finally:
                bar.close()
        self.timings[name] = time.perf_counter() - start
        self.log(f"[{name}] computed {len(todo)} of {len(parts)} chunks, reused {len(parts) - len(todo)} "
                 f"({n:,} {job.unit}s, {self.timings[name]:.1f} s)")
        if crashed:
            self.log(f"[{name}] {crashed} {job.unit}(s) crashed their worker twice: recorded as {job.crashed_label} "
                     "(not cached; a later run tries them again)")
        return pd.concat(results, ignore_index=True) if results else pd.DataFrame()

    def run(self, stages: Sequence[Stage], values: dict[str, Any]) -> dict[str, Any]:
        """Execute declared stages in order; `values` holds the study's inputs and receives each result."""
        for stage in stages:
            missing = [name for name in stage.inputs if name not in values]
            if missing:
                raise KeyError(f"stage {stage.name} needs {', '.join(missing)}, which no earlier stage gives")
            args = [values[name] for name in stage.inputs]
            if stage.chunked:
                job, table, chunk_size = stage.fn(*args)
                values[stage.name] = self.map(stage.name, job, table, chunk_size)
            else:
                values[stage.name] = self.stage(stage.name, stage.fn, *args)
        return values

    def _check_sources(self, job: ChunkJob) -> None:
        changed = job.changed()
        if changed:
            raise SourceChanged(f"{', '.join(changed)} changed on disk since this run started: results computed "
                                "from now on could come from either version, so the run stops (finished chunks "
                                "are kept). Run it again to continue with the new code.")

    def _load_chunk(self, name: str, job: ChunkJob, key: str, part: pd.DataFrame) -> pd.DataFrame | None:
        table = self.chunks.load(key)
        if table is None:
            return None
        expected = list(part.columns) + list(job.columns)
        if (list(table.columns) != expected or len(table) != len(part)
                or not np.array_equal(table[list(part.columns)].to_numpy(), part.to_numpy())):
            self.log(f"[{name}] cached chunk {self.chunks.path(key)} does not hold its rows: recomputing")
            return None
        return table

    def _run_chunks(self, name: str, job: ChunkJob, parts: list[pd.DataFrame], todo: list[int],
                    on_chunk: Callable[[int, pd.DataFrame], None], on_rows: Callable[[pd.DataFrame], None]) -> None:
        """Run chunks `todo` of `parts` until each is done, surviving worker deaths.

        A task is (chunk, None) for a whole chunk or (chunk, row) for one row of a split chunk. Tasks
        run in parallel rounds; a crash loses the round's unfinished tasks, which the next round runs
        again. Deaths are counted per task when the pool can blame one; the tasks it cannot tell apart
        run alone from then on, so it can."""
        Task = tuple[int, int | None]
        pending: list[Task] = [(i, None) for i in todo]
        deaths: Counter[Task] = Counter()
        alone: set[Task] = set()
        rows: dict[int, dict[int, pd.DataFrame]] = {}
        blind = 0

        def rows_of(task: Task) -> pd.DataFrame:
            i, row = task
            return parts[i] if row is None else parts[i].iloc[row:row + 1]

        def finish(task: Task, table: pd.DataFrame) -> None:
            pending.remove(task)
            alone.discard(task)
            on_rows(table)
            i, row = task
            if row is None:
                on_chunk(i, table)
                return
            rows.setdefault(i, {})[row] = table
            if len(rows[i]) == len(parts[i]):
                on_chunk(i, pd.concat([rows[i][r] for r in range(len(parts[i]))], ignore_index=True))

        while pending:
            group = [t for t in pending if t not in alone] or [next(t for t in pending if t in alone)]
            try:
                map_chunks(job.fn, [rows_of(t) for t in group], self.executor,
                           lambda j, table, group=group: finish(group[j], table), isolate=True)
            except WorkerCrashed as crash:
                for j, count in crash.deaths.items():
                    deaths[group[j]] += count
                alone.update(group[j] for j in crash.suspects)
                lost = sum(1 for t in group if t in pending)
                blind = 0 if crash.deaths or crash.suspects else blind + 1
                if blind >= MAX_BLIND_CRASHES:
                    alone.update(pending)
                self.log(f"[{name}] a worker process died ({crash.reason}: a segfault? out of memory?); running {lost} "
                         "unfinished task(s) again"
                         + (f", {len(crash.suspects)} of them one at a time" if crash.suspects else ""))
            for task in [t for t in pending if deaths[t] >= MAX_DEATHS]:
                i, row = task
                chunk = rows_of(task)
                if row is None and len(chunk) > 1:
                    pending.remove(task)
                    alone.discard(task)
                    pending.extend((i, r) for r in range(len(chunk)))
                    self.log(f"[{name}] chunk of {chunk.columns[0]} {chunk.iloc[0, 0]}..."
                             f"{chunk.iloc[-1, 0]} crashed its worker {deaths[task]} times: "
                             f"running its {len(chunk)} {job.unit}s one by one")
                else:
                    self.log(f"[{name}] {chunk.columns[0]} {chunk.iloc[0, 0]} crashed its worker "
                             f"{deaths[task]} times: recorded as {job.crashed_label}")
                    finish(task, job.crashed(chunk))
