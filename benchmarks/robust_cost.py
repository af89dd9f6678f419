"""The robust stage's ensembles against a nominal sweep, per simulated MuJoCo step, in one run: the ensembles
should cost what a nominal sweep costs per run.

Runs differ in length (the screen keeps the designs that fly to a landing; dt/2 members take twice the
steps), so the unit is the simulated step: process CPU time of everything (planning, rules, member specs,
engine loads, landing margins, the rows) over the steps MuJoCo simulated, and the part of it inside
the engine's `rollout`. "nominal": `simulate_chunk` over the designs that enter the robust stage (the screen,
`robust.entering`); "robust": `robust_chunk` over the same designs in chunks of each given size.
Alternating rounds; medians. With `--groups a,b` the ensembles of each robust group (conf/robust) over the
same designs in chunks of the first size instead, per step and per member run (a builder member may take
dt/4 and has its own masses and crouch, set per slot).

    PYTHONPATH=. .venv/bin/python benchmarks/robust_cost.py [n_sampled] [rounds] [chunk sizes...]
    PYTHONPATH=. .venv/bin/python benchmarks/robust_cost.py --groups default,builder [n_sampled] [rounds] [size]
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

from benchmarks.helpers import counted_steps
from pipeline.cli import compose_config
from pipeline.config import RobustConfig
from pipeline.ensembles.ensemble import entering, robust_chunk
from pipeline.model.design import PARAMETERS
from pipeline.runs.simulate import simulate_chunk
from tests.conftest import jump_config, jump_spec
from tests.test_jump import grid_sample


def per_step(fn: Callable[[], object]) -> tuple[float, float, int]:
    """(us of CPU per simulated step, of them inside rollout, steps) of fn()."""
    with counted_steps() as count:
        t = time.process_time()
        fn()
        cost = time.process_time() - t
    return cost / count["steps"] * 1e6, count["inside"] / count["steps"] * 1e6, count["steps"]


def entered_designs(n: int, rc: RobustConfig) -> tuple[object, pd.DataFrame]:
    """(sweep spec, the designs of n sampled ones that enter the robust stage)."""
    cfg = jump_config("sim=mujoco")
    spec = jump_spec("sim=mujoco").sweep_key()
    designs = pd.DataFrame([{"design_id": i, **{p: getattr(d, p) for p in PARAMETERS}}
                            for i, d in enumerate(grid_sample(n, seed=5))])
    nominal = simulate_chunk(spec, designs)
    entered = designs[entering(nominal, cfg.outcome.height_threshold, rc).to_numpy()]
    print(f"{len(entered)} of {n} sampled designs enter the robust stage (defaults: dt factors {rc.dt_factors}, "
          f"first_runs {rc.first_runs})")
    return spec, entered


def groups(names: list[str], n: int, rounds: int, size: int) -> None:
    """Each robust group's ensembles over the same entered designs: CPU per step and per member run."""
    configs = {g: OmegaConf.to_object(compose_config("pipeline", [f"robust={g}"])).robust for g in names}
    spec, entered = entered_designs(n, configs[names[0]])
    results: dict[str, list] = {g: [] for g in names}
    for _ in range(rounds):
        for g, rc in configs.items():
            tables: list[pd.DataFrame] = []
            with counted_steps() as count:
                t = time.process_time()
                tables += [robust_chunk(rc, spec, entered[i:i + size]) for i in range(0, len(entered), size)]
                cost = time.process_time() - t
            runs = int(pd.concat(tables)["runs"].sum())
            results[g].append((cost / count["steps"] * 1e6, cost / runs * 1e3, count["steps"] / runs, runs))
    base = np.median([r[1] for r in results[names[0]]])
    print(f"{'group':10} {'us/step':>8} {'ms/run':>7} {'steps/run':>10} {'runs':>6} {'per run vs ' + names[0]:>16}")
    for g, rows in results.items():
        step, run, length = (np.median([r[i] for r in rows]) for i in range(3))
        print(f"{g:10} {step:8.2f} {run:7.2f} {length:10.0f} {rows[0][3]:6d} {run / base:15.3f}x")


def main(n: int, rounds: int, sizes: list[int]) -> None:
    rc = RobustConfig()
    spec, entered = entered_designs(n, rc)
    results: dict[str, list] = {"nominal": [], **{f"robust, chunks of {s}": [] for s in sizes}}
    for _ in range(rounds):
        results["nominal"].append(per_step(lambda: simulate_chunk(spec, entered)))
        for s in sizes:
            results[f"robust, chunks of {s}"].append(per_step(
                lambda s=s: [robust_chunk(rc, spec, entered[i:i + s]) for i in range(0, len(entered), s)]))
    base = np.median([r[0] for r in results["nominal"]])
    print(f"{'':24} {'us/step':>8} {'in rollout':>11} {'vs nominal':>11} {'steps':>9}")
    for name, rows in results.items():
        cost, inside = np.median([r[0] for r in rows]), np.median([r[1] for r in rows])
        print(f"{name:24} {cost:8.2f} {inside:11.2f} {cost / base:10.3f}x {rows[0][2]:9d}")


if __name__ == "__main__":
    named = sys.argv[1:3] if sys.argv[1:2] == ["--groups"] else []
    args = [int(a) for a in sys.argv[1 + len(named):]]
    n, rounds = (args[0] if args else 2000), (args[1] if len(args) > 1 else 3)
    if named:
        groups(named[1].split(","), n, rounds, (args[2:] or [200])[0])
    else:
        main(n, rounds, args[2:] or [50, 200])
