"""The cached DAG: each stage's result is keyed by its code version, its config slice and its inputs.

Stages run in the client process through `joblib.Memory` (which hashes the arguments: config slices
and input tables); simulations run as chunks through `pipeline.executor` and are stored per chunk by
`pipeline.cache.ChunkStore`, so an interrupted sweep resumes with every finished chunk. Each stage
prints whether it was computed or reused.
"""

from __future__ import annotations

import functools
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import pandas as pd
from tqdm import tqdm

from pipeline.cache import ChunkStore, code_version
from pipeline.config import DesignConfig, ExecutorConfig, JumpConfig, PipelineConfig
from pipeline.executor import map_chunks
from pipeline.outcome import SUCCESS
from pipeline.stages.simulate import simulate_chunk


def simulation_key(cfg: JumpConfig) -> dict:
    """The config as a simulation depends on it: the other engines' settings blocks left out, so
    tuning MuJoCo does not invalidate pybullet results."""
    data = asdict(cfg)
    for engine in ("mujoco", "ode"):
        if cfg.sim.engine != engine:
            data["sim"].pop(engine, None)
    return data


def _run_stage(version: str, fn: Callable[..., Any], *args: Any) -> Any:
    """What joblib.Memory caches: `version` is in the arguments, so code edits invalidate."""
    return fn(*args)


def jump_slice(cfg: PipelineConfig, dt: float | None = None) -> JumpConfig:
    """The part of the config a simulation depends on (not the single-jump `design`)."""
    sim = cfg.sim if dt is None else replace(cfg.sim, dt=dt)
    return JumpConfig(robot=cfg.robot, actuator=cfg.actuator, tendon=cfg.tendon, sim=sim, outcome=cfg.outcome,
                      design=DesignConfig(0.0, 0.0, 0.0, 0.0))


class Runner:
    def __init__(self, cache_dir: str | Path, executor: ExecutorConfig, chunk_size: int, log=print):
        root = Path(cache_dir)
        self.memory = joblib.Memory(root / "stages", verbose=0)
        self.chunks = ChunkStore(root / "chunks")
        self.executor = executor
        self.chunk_size = chunk_size
        self.log = log
        self.timings: dict[str, float] = {}

    def stage(self, name: str, fn: Callable[..., Any], *args: Any) -> Any:
        version = code_version(fn.__module__)
        cached = self.memory.cache(_run_stage)
        reused = cached.check_call_in_cache(version, fn, *args)
        start = time.perf_counter()
        result = cached(version, fn, *args)
        self.timings[name] = time.perf_counter() - start
        self.log(f"[{name}] {'reused' if reused else 'computed'} ({self.timings[name]:.1f} s)")
        return result

    def simulate(self, name: str, cfg: JumpConfig, designs: pd.DataFrame) -> pd.DataFrame:
        """Outcome table for `designs`, chunk by chunk, in parallel, with progress and resume."""
        start = time.perf_counter()
        version = code_version("pipeline.stages.simulate", cfg.sim.engine)
        n = len(designs)
        parts = [designs.iloc[i:i + self.chunk_size] for i in range(0, n, self.chunk_size)]
        keys = [joblib.hash((version, simulation_key(cfg), part.to_numpy())) for part in parts]
        results: list[pd.DataFrame | None] = [self.chunks.load(k) for k in keys]
        todo = [i for i, r in enumerate(results) if r is None]
        done = n - sum(len(parts[i]) for i in todo)
        wins = sum(int((r["category"] == SUCCESS).sum()) for r in results if r is not None)
        if todo:
            bar = tqdm(total=n, initial=done, unit="design", desc=name, file=sys.stderr, smoothing=0.05,
                       dynamic_ncols=True, mininterval=1.0)
            bar.set_postfix(successes=wins)

            def on_result(j: int, table: pd.DataFrame) -> None:
                nonlocal wins
                i = todo[j]
                self.chunks.save(keys[i], table)
                results[i] = self.chunks.load(keys[i])  # as a re-run will see it: same dtypes, same hashes
                wins += int((table["category"] == SUCCESS).sum())
                bar.update(len(table))
                bar.set_postfix(successes=wins)

            try:
                map_chunks(functools.partial(simulate_chunk, cfg), [parts[i] for i in todo], self.executor,
                           on_result)
            finally:
                bar.close()
        self.timings[name] = time.perf_counter() - start
        self.log(f"[{name}] computed {len(todo)} of {len(parts)} chunks, reused {len(parts) - len(todo)} "
                 f"({n:,} designs, {self.timings[name]:.1f} s)")
        table = pd.concat(results, ignore_index=True) if results else pd.DataFrame()
        return table


def sample_failures(outcomes: pd.DataFrame, n: int, seed: int) -> pd.DataFrame:
    failures = outcomes[outcomes["category"] != SUCCESS]
    if len(failures) <= n:
        return failures
    return failures.iloc[np.sort(np.random.default_rng(seed).choice(len(failures), n, replace=False))]
