"""The robust stage's ensembles against a nominal sweep, per simulated MuJoCo step, in one run (issue 15:
"the ensembles run at the same per-run cost as a nominal sweep").

Runs differ in length (the screen keeps the designs that fly to a landing; dt/2 members take twice the
steps), so the unit is the simulated step: process CPU time of everything (planning, rules, member specs,
engine loads, landing margins, the rows) over the steps MuJoCo simulated, and the part of it inside
`mujoco.rollout`. "nominal": `simulate_chunk` over the designs that enter the robust stage (the screen,
`robust.entering`); "robust": `robust_chunk` over the same designs in chunks of each given size.
Alternating rounds; medians.

    PYTHONPATH=. .venv/bin/python benchmarks/robust_cost.py [n_sampled] [rounds] [chunk sizes...]
"""

from __future__ import annotations

import contextlib
import sys
import time
from collections.abc import Callable, Iterator

import numpy as np
import pandas as pd

from pipeline.analyses.robust.ensemble import entering, robust_chunk
from pipeline.config import RobustConfig
from pipeline.model.design import PARAMETERS
from pipeline.sim.engine import mujoco_engine
from pipeline.stages.simulate import simulate_chunk
from tests.conftest import jump_config
from tests.test_jump import grid_sample


@contextlib.contextmanager
def counted_steps() -> Iterator[dict]:
    """Count the steps (and CPU seconds) every native MuJoCo engine simulates while the block runs."""
    original = mujoco_engine.MuJoCoWireEngine._simulate
    count = {"steps": 0, "inside": 0.0}

    def counting(self, slots, begin, ctrl, state, sensors):
        count["steps"] += ctrl.shape[0] * ctrl.shape[1]
        t = time.process_time()
        original(self, slots, begin, ctrl, state, sensors)
        count["inside"] += time.process_time() - t

    mujoco_engine.MuJoCoWireEngine._simulate = counting
    try:
        yield count
    finally:
        mujoco_engine.MuJoCoWireEngine._simulate = original


def per_step(fn: Callable[[], object]) -> tuple[float, float, int]:
    """(us of CPU per simulated step, of them inside rollout, steps) of fn()."""
    with counted_steps() as count:
        t = time.process_time()
        fn()
        cost = time.process_time() - t
    return cost / count["steps"] * 1e6, count["inside"] / count["steps"] * 1e6, count["steps"]


def main(n: int, rounds: int, sizes: list[int]) -> None:
    cfg = jump_config("sim=mujoco")
    rc = RobustConfig()
    designs = pd.DataFrame([{"design_id": i, **{p: getattr(d, p) for p in PARAMETERS}}
                            for i, d in enumerate(grid_sample(n, seed=5))])
    nominal = simulate_chunk(cfg, designs)
    entered = designs[entering(nominal, cfg.outcome.height_threshold, rc).to_numpy()]
    print(f"{len(entered)} of {n} sampled designs enter the robust stage (defaults: dt factors {rc.dt_factors}, "
          f"first_runs {rc.first_runs})")
    results: dict[str, list] = {"nominal": [], **{f"robust, chunks of {s}": [] for s in sizes}}
    for _ in range(rounds):
        results["nominal"].append(per_step(lambda: simulate_chunk(cfg, entered)))
        for s in sizes:
            results[f"robust, chunks of {s}"].append(per_step(
                lambda s=s: [robust_chunk(rc, cfg, entered[i:i + s]) for i in range(0, len(entered), s)]))
    base = np.median([r[0] for r in results["nominal"]])
    print(f"{'':24} {'us/step':>8} {'inside rollout':>15} {'vs nominal':>11} {'steps':>9}")
    for name, rows in results.items():
        cost, inside = np.median([r[0] for r in rows]), np.median([r[1] for r in rows])
        print(f"{name:24} {cost:8.2f} {inside:15.2f} {cost / base:10.3f}x {rows[0][2]:9d}")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(args[0] if args else 2000, args[1] if len(args) > 1 else 3, args[2:] or [50, 200])
