"""The cached DAG: each stage's result is keyed by its code version, its config slice and its inputs.

Stages run in the client process through `joblib.Memory` (which hashes the arguments: config slices
and input tables); simulations run as chunks through `pipeline.study.executor` and are stored per chunk by
`pipeline.study.cache.ChunkStore`, so an interrupted sweep resumes with every finished chunk. Each stage
prints whether it was computed or reused.

Faults lose nothing:
- a cache entry that does not load, or loads as something else than was stored (a stage result is
  stored with its hash; a chunk must hold exactly its designs), is recomputed, and the log says so;
- a worker process that dies costs the chunks it was running a retry: the chunks are run again, alone
  if the pool cannot tell which one killed it; a chunk that killed its worker twice is split into
  single-design tasks, and a design that killed its worker twice becomes an `engine_crash` row (not
  cached, so a later run tries it again);
- a simulation source file edited during a sweep stops it (`SourceChanged`) before a result of
  uncertain code is stored.
"""

from __future__ import annotations

import functools
import io
import pickle
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import pandas as pd
from tqdm import tqdm

from pipeline.config import DesignConfig, ExecutorConfig, JumpConfig, PipelineConfig
from pipeline.sim.outcome import ENGINE_CRASH, SUCCESS, Outcome
from pipeline.study.cache import ChunkStore, changed_sources, code_version
from pipeline.study.executor import WorkerCrashed, map_chunks
from pipeline.study.stages import simulate as simulate_module
from pipeline.study.stages.simulate import simulate_chunk

SIMULATE_MODULE = "pipeline.study.stages.simulate"
MAX_DEATHS = 2  # worker deaths a task may cause before it is split (chunk) or recorded (design)
MAX_BLIND_CRASHES = 3  # crashes nobody can be blamed for before every task runs alone


class SourceChanged(RuntimeError):
    """A file the simulate stage's code version hashed changed on disk during the sweep."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a simulation stage; its message says how much of the stage is stored (the entry
    point prints it as its one line)."""


def simulation_key(cfg: JumpConfig) -> dict:
    """The config as a simulation depends on it: the other engines' settings blocks left out, so
    tuning MuJoCo does not invalidate pybullet results."""
    data = asdict(cfg)
    for engine in ("mujoco", "ode"):
        if cfg.sim.engine != engine:
            data["sim"].pop(engine, None)
    return data


def _run_stage_checked(version: str, fn: Callable[..., Any], *args: Any) -> tuple[str, Any]:
    """What joblib.Memory caches: `version` is in the arguments, so code edits invalidate; the result
    is stored with its hash, so a corrupted entry that still unpickles is caught on loading. The hash is
    taken of the result as loading will see it (a pickle round trip consolidates pandas' blocks, which
    changes joblib.hash of an unconsolidated DataFrame)."""
    result = pickle.loads(pickle.dumps(fn(*args), protocol=pickle.HIGHEST_PROTOCOL))
    return joblib.hash(result), result


def jump_slice(cfg: PipelineConfig, dt: float | None = None) -> JumpConfig:
    """The part of the config a simulation depends on (not the single-jump `design`)."""
    sim = cfg.sim if dt is None else replace(cfg.sim, dt=dt)
    return JumpConfig(robot=cfg.robot, actuator=cfg.actuator, tendon=cfg.tendon, sim=sim, outcome=cfg.outcome,
                      design=DesignConfig(0.0, 0.0, 0.0, 0.0))


def crash_rows(designs: pd.DataFrame) -> pd.DataFrame:
    """What `simulate_chunk` would have returned, with every design an `engine_crash` (all NaN)."""
    row = Outcome.not_simulated(ENGINE_CRASH, ENGINE_CRASH).as_row()
    table = pd.DataFrame([row] * len(designs), columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)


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

    def simulate(self, name: str, cfg: JumpConfig, designs: pd.DataFrame,
                 chunk_fn: Callable[[JumpConfig, pd.DataFrame], pd.DataFrame] | None = None,
                 chunk_size: int | None = None) -> pd.DataFrame:
        """Outcome table for `designs`, chunk by chunk, in parallel, with progress and resume.

        `chunk_fn(cfg, designs)` (default `simulate_chunk`) must return `simulate_chunk`'s table; a
        stand-in (tests) is part of the chunk keys, so its results never mix with the real ones."""
        start = time.perf_counter()
        fn = simulate_chunk if chunk_fn is None else chunk_fn
        engine = str(cfg.sim.engine)
        version = code_version(SIMULATE_MODULE, engine)
        if fn is not simulate_module.simulate_chunk:
            version = joblib.hash((version, fn))  # by reference: module and name (and a partial's args)
        n = len(designs)
        size = chunk_size or self.chunk_size
        parts = [designs.iloc[i:i + size] for i in range(0, n, size)]
        keys = [joblib.hash((version, simulation_key(cfg), part.to_numpy())) for part in parts]
        results: list[pd.DataFrame | None] = [self._load_chunk(name, k, p) for k, p in zip(keys, parts, strict=True)]
        todo = [i for i, r in enumerate(results) if r is None]
        done = n - sum(len(parts[i]) for i in todo)
        wins = sum(int((r["category"] == SUCCESS).sum()) for r in results if r is not None)
        crashed = 0
        if todo:
            self._check_sources(engine)  # workers import the simulation code now: is it still the hashed one?
            bar = tqdm(total=n, initial=done, unit="design", desc=name, file=sys.stderr, smoothing=0.05,
                       dynamic_ncols=True, mininterval=1.0)
            bar.set_postfix(successes=wins)

            def on_designs(table: pd.DataFrame) -> None:
                nonlocal wins
                wins += int((table["category"] == SUCCESS).sum())
                bar.update(len(table))
                bar.set_postfix(successes=wins)

            stored = [len(parts) - len(todo), done]  # chunks, designs in the cache

            def on_chunk(i: int, table: pd.DataFrame) -> None:
                nonlocal crashed
                self._check_sources(engine)  # before storing: was this computed by the hashed code?
                lost = int((table["category"] == ENGINE_CRASH).sum())
                if lost:  # not cached: a later run tries these designs again
                    crashed += lost
                    results[i] = _round_trip(table)
                    return
                self.chunks.save(keys[i], table)
                stored[0] += 1
                stored[1] += len(table)
                results[i] = self.chunks.load(keys[i])  # as a re-run will see it: same dtypes, same hashes
                if results[i] is None:
                    raise OSError(f"chunk {self.chunks.path(keys[i])} did not read back after writing it")

            try:
                self._run_chunks(name, functools.partial(fn, cfg), parts, todo, on_chunk, on_designs)
            except KeyboardInterrupt as err:
                raise Interrupted(f"[{name}] {stored[0]} of {len(parts)} chunks ({stored[1]:,} of {n:,} designs) "
                                  f"are stored in {self.chunks.root}") from err
            finally:
                bar.close()
        self.timings[name] = time.perf_counter() - start
        self.log(f"[{name}] computed {len(todo)} of {len(parts)} chunks, reused {len(parts) - len(todo)} "
                 f"({n:,} designs, {self.timings[name]:.1f} s)")
        if crashed:
            self.log(f"[{name}] {crashed} design(s) crashed their worker twice: recorded as {ENGINE_CRASH} "
                     f"(not cached; a later run tries them again)")
        table = pd.concat(results, ignore_index=True) if results else pd.DataFrame()
        return table

    def _check_sources(self, engine: str) -> None:
        changed = changed_sources(SIMULATE_MODULE, engine)
        if changed:
            raise SourceChanged(f"{', '.join(changed)} changed on disk since this run started: results computed "
                                "from now on could come from either version, so the sweep stops (finished chunks "
                                "are kept). Run it again to continue with the new code.")

    def _load_chunk(self, name: str, key: str, part: pd.DataFrame) -> pd.DataFrame | None:
        table = self.chunks.load(key)
        if table is None:
            return None
        expected = list(part.columns) + Outcome.columns()
        if (list(table.columns) != expected or len(table) != len(part)
                or not np.array_equal(table[list(part.columns)].to_numpy(), part.to_numpy())):
            self.log(f"[{name}] cached chunk {self.chunks.path(key)} does not hold its designs: recomputing")
            return None
        return table

    def _run_chunks(self, name: str, fn: Callable[[pd.DataFrame], pd.DataFrame], parts: list[pd.DataFrame],
                    todo: list[int], on_chunk: Callable[[int, pd.DataFrame], None],
                    on_designs: Callable[[pd.DataFrame], None]) -> None:
        """Run chunks `todo` of `parts` until each is done, surviving worker deaths.

        A task is (chunk, None) for a whole chunk or (chunk, row) for one design of a split chunk. Tasks
        run in parallel rounds; a crash loses the round's unfinished tasks, which the next round runs
        again. Deaths are counted per task when the pool can blame one; the tasks it cannot tell apart
        run alone from then on, so it can."""
        Task = tuple[int, int | None]
        pending: list[Task] = [(i, None) for i in todo]
        deaths: Counter[Task] = Counter()
        alone: set[Task] = set()
        rows: dict[int, dict[int, pd.DataFrame]] = {}
        blind = 0

        def designs_of(task: Task) -> pd.DataFrame:
            i, row = task
            return parts[i] if row is None else parts[i].iloc[row:row + 1]

        def finish(task: Task, table: pd.DataFrame) -> None:
            pending.remove(task)
            alone.discard(task)
            on_designs(table)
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
                map_chunks(fn, [designs_of(t) for t in group], self.executor,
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
                chunk = designs_of(task)
                if row is None and len(chunk) > 1:
                    pending.remove(task)
                    alone.discard(task)
                    pending.extend((i, r) for r in range(len(chunk)))
                    self.log(f"[{name}] chunk of design_id {chunk['design_id'].iloc[0]}..."
                             f"{chunk['design_id'].iloc[-1]} crashed its worker {deaths[task]} times: "
                             f"running its {len(chunk)} designs one by one")
                else:
                    self.log(f"[{name}] design_id {chunk['design_id'].iloc[0]} crashed its worker "
                             f"{deaths[task]} times: recorded as {ENGINE_CRASH}")
                    finish(task, crash_rows(chunk))


def sample_failures(outcomes: pd.DataFrame, n: int, seed: int) -> pd.DataFrame:
    """Up to n failures, at random; never an engine_crash (re-simulating it would crash again)."""
    failures = outcomes[~outcomes["category"].isin((SUCCESS, ENGINE_CRASH))]
    if len(failures) <= n:
        return failures
    return failures.iloc[np.sort(np.random.default_rng(seed).choice(len(failures), n, replace=False))]
