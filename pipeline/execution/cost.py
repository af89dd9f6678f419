"""What a sweep will cost, roughly, said before it runs: its designs times the engine's measured CPU time
per design (`Engine.design_ms`, at dt = 1 ms) scaled by 1 ms / dt, shared by the executor's workers."""

from __future__ import annotations

from pipeline.config import ENGINES, ExecutorConfig
from pipeline.execution.executor import worker_count


def sweep_seconds(designs: int, engine: object, dt: float, executor: ExecutorConfig, native: bool = True) -> float:
    """Wall seconds for `designs` designs in `engine` at timestep `dt` [s] (nan if the engine's cost is
    unmeasured); `native`: the engine runs the wire itself where it can (tendon=wire)."""
    entry = ENGINES[str(engine)]
    ms = entry.native_ms if native and entry.native_ms is not None else entry.design_ms
    if ms is None:
        return float("nan")
    return designs * ms * 1e-3 * (1e-3 / dt) / worker_count(executor)


# CPU seconds per trial (docs/optimize.md, "Cost"): the search in MuJoCo alone at the robust group's own ranges,
# and one whose trials that reach `optimize.engine_rung` run in the other engines too (the default study,
# under a builder's tolerances: the slower of two whole 700-trial studies timed on two cores). Both paces grow
# as the search finds robots worth more runs.
OPTIMIZE_TRIAL_CPU_S = {"one engine": 0.6, "every engine": 6.1}


def optimize_seconds(trials: int, executor: ExecutorConfig, across_engines: bool) -> float:
    """Wall seconds of a search of `trials` trials shared by the executor's workers (the re-runs after it
    take a few minutes more)."""
    per_trial = OPTIMIZE_TRIAL_CPU_S["every engine" if across_engines else "one engine"]
    return trials * per_trial / worker_count(executor)


def duration(seconds: float) -> str:
    """A rough duration: 'about 40 s', 'about 12 min', 'about 2.5 h' ('an unknown time' for nan)."""
    if seconds != seconds:
        return "an unknown time"
    if seconds < 90:
        return f"about {max(1, round(seconds))} s"
    if seconds < 5400:
        return f"about {round(seconds / 60)} min"
    return f"about {seconds / 3600:.1f} h"
