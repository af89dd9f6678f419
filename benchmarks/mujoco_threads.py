"""One process stepping MuJoCo on native threads against the process pool, for the native loop.

The same designs three ways, wall time of the `run_many` calls (groups of 500, a sweep's chunk), each
way in fresh worker processes of one spawn pool, alternating round by round; medians:
"threads": one process, `mujoco.rollout` splitting each block's slots over NTHREAD native threads (the
Python of the loop stays on one thread, holding the GIL); "processes": two processes, half the designs
each, one thread each (what the sweep's pool does), the slower half's time; "one": one process, one
thread. Also whether the threaded rows equal the serial ones bit for bit. Only meaningful on an
otherwise idle machine with 2 free cores (with other work running, neither way can gain).

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_threads.py [n_designs] [rounds]
"""

from __future__ import annotations

import json
import multiprocessing
import statistics
import sys
import time

import mujoco
from mujoco import rollout

from benchmarks.mujoco_loop import native_jumper
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.jumper import NATIVE_SLOTS
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config
from tests.test_jump import grid_sample

NTHREAD = 2
CHUNK = 500


class ThreadedEngine(MuJoCoWireEngine):
    """The native engine with `mujoco.rollout` on `nthread` threads (one MjData each)."""

    def __init__(self, physics, capacity: int, nthread: int):
        super().__init__(physics, capacity)
        self._pool.close()
        self._pool = rollout.Rollout(nthread=nthread)
        self._datas = [self.data] + [mujoco.MjData(self.model) for _ in range(nthread - 1)]

    def _simulate(self, slots, begin, ctrl, state, sensors):
        self._pool.rollout([self._models[s] for s in slots], self._datas, begin, ctrl,
                           control_spec=mujoco.mjtState.mjSTATE_CTRL.value, skip_checks=True, nstep=ctrl.shape[1],
                           initial_warmstart=None, state=state, sensordata=sensors)


def work(args: tuple[int, int, int, int]) -> tuple[float, str]:
    """(wall seconds, outcome rows as JSON) of designs first..last of the sample on nthread threads."""
    n, first, last, nthread = args
    cfg = jump_config("sim=mujoco")
    physics = run_spec(cfg).physics
    engine = ThreadedEngine(physics, NATIVE_SLOTS, nthread) if nthread > 1 else MuJoCoWireEngine(physics, NATIVE_SLOTS)
    jumper = native_jumper(cfg, engine)
    designs = grid_sample(n, seed=5)[first:last]
    jumper.run_many(designs[:50])  # warm up
    t = time.perf_counter()
    rows = [o.as_row() for i in range(0, len(designs), CHUNK) for o, _ in jumper.run_many(designs[i:i + CHUNK])]
    return time.perf_counter() - t, json.dumps(rows)


def main(n: int, rounds: int) -> None:
    cost = {"threads": [], "processes": [], "one": []}
    same = True
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        for _ in range(rounds):
            seconds, threaded = pool.apply(work, ((n, 0, n, NTHREAD),))
            cost["threads"].append(seconds)
            halves = pool.map(work, [(n, 0, n // 2, 1), (n, n // 2, n, 1)])
            cost["processes"].append(max(h[0] for h in halves))
            seconds, serial = pool.apply(work, ((n, 0, n, 1),))
            cost["one"].append(seconds)
            same &= threaded == serial
    one = statistics.median(cost["one"])
    print(f"{n} designs, {rounds} rounds, wall time of run_many (median):")
    for name, values in cost.items():
        print(f"{name:9s} {statistics.median(values):6.2f} s  speed-up vs one {one / statistics.median(values):.2f}x")
    print(f"threaded rows identical to serial: {same}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000, int(sys.argv[2]) if len(sys.argv) > 2 else 3)
