"""Our MuJoCo cost per kept step beside MuJoCo's floor for the same work, in one run (issue 15).

"ours": the designs through `Jumper.run_many` in groups of GROUP (as engine_cost.py and a sweep's
chunks), process CPU time per kept step (the steps up to each run's stop), split into the time inside
`mujoco.rollout` (MuJoCo stepping everything the loop simulates, re-runs and steps past the stop
included) and the rest (Python: planning, rules, logs). "floor": the same compiled model replaying
exactly the kept steps of the same designs with their tensions, one `mujoco.rollout` call per design,
no Python per step (benchmarks/mujoco_traces.py; it reproduces the pipeline's states bit for bit).
Both alternate round by round; medians. Extra arguments are Hydra overrides (e.g. the settings before
issue 15: sim.mujoco.ground_pairs=false 'sim.mujoco.disable=[]' sim.mujoco.profiler=true).

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_floor.py [n_designs] [rounds] [overrides...]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from benchmarks.mujoco_loop import CountingEngine
from benchmarks.mujoco_traces import Replay, collect
from pipeline.sim.engine.mujoco_engine import set_profiler
from pipeline.sim.jumper import NATIVE_SLOTS, Jumper
from tests.conftest import jump_config
from tests.test_jump import grid_sample

GROUP = 100


def main(n: int, rounds: int, overrides: list[str]) -> None:
    cfg = jump_config("sim=mujoco", *overrides)
    jumper = Jumper(cfg, engine=CountingEngine(Jumper(cfg).robot, cfg.sim, NATIVE_SLOTS))
    designs = grid_sample(n, seed=99)
    traces = collect(n, 99, *overrides)
    replay = Replay(jumper.engine)
    set_profiler(cfg.sim.mujoco.profiler)
    ours, inside, floor, err = [], [], [], 0.0
    for _ in range(rounds):
        eng = jumper.engine
        eng.simulated, eng.inside, kept, cost = 0, 0.0, 0, 0.0
        for first in range(0, n, GROUP):
            t = time.process_time()
            results = jumper.run_many(designs[first:first + GROUP])
            cost += time.process_time() - t
            kept += sum(outcome.steps for outcome, _ in results)
        ours.append(cost / kept * 1e6)
        inside.append(eng.inside / kept * 1e6)
        t = time.process_time()
        _, steps, err = replay.run(traces)
        floor.append((time.process_time() - t) / steps * 1e6)
        assert steps == kept, (steps, kept)
    ours, inside, floor = (np.array(v) for v in (ours, inside, floor))
    med = np.median
    print(f"{n} designs, {kept / n:.0f} kept steps per design ({eng.simulated / kept:.3f}x simulated), "
          f"{rounds} rounds; overrides: {' '.join(overrides) or '(defaults)'}")
    print(f"floor (bare rollout of the kept steps)  {med(floor):5.2f} us/step   max |q - pipeline| {err:.1e}")
    print(f"ours                                    {med(ours):5.2f} us/kept step = {med(ours / floor):.2f}x floor "
          f"({med(ours) * kept / n / 1e3:.2f} ms/design)")
    print(f"  inside mujoco.rollout                 {med(inside):5.2f} us/kept step = {med(inside / floor):.2f}x floor")
    print(f"  Python around it                      {med(ours - inside):5.2f} us/kept step = "
          f"{med((ours - inside) / floor):.2f}x floor")

if __name__ == "__main__":
    args = sys.argv[1:]
    n = int(args.pop(0)) if args and args[0].isdigit() else 300
    rounds = int(args.pop(0)) if args and args[0].isdigit() else 5
    main(n, rounds, args)
