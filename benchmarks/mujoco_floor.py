"""Our MuJoCo cost per kept step beside MuJoCo's floor for the same work, with MuJoCo's speed settings off
("before") and on ("after", the defaults), in one run.

"ours": the designs through `Jumper.run_many` in groups of GROUP (as engine_cost.py and a sweep's
chunks), process CPU time per kept step (the steps up to each run's stop), split into the time inside
the engine's `rollout` (MuJoCo stepping everything the loop simulates, steps past the stop included) and
the rest (Python: planning, rules, logs). "floor": the same compiled model replaying
exactly the kept steps of the same designs with their tensions, one `mujoco.rollout` call per design,
no Python per step (benchmarks/helpers.py; it reproduces the pipeline's states bit for bit).
"before" = BEFORE below, "after" = the defaults plus any overrides given. Everything alternates round by
round; medians.

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_floor.py [n_designs] [rounds] [overrides...]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from benchmarks.helpers import Replay, collect, counted_steps
from pipeline.sim.engine.mujoco_engine import set_profiler
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_jump import grid_sample

GROUP = 100
BEFORE = ["sim.mujoco.ground_pairs=false", "sim.mujoco.disable=[]", "sim.mujoco.profiler=true"]  # the levers off


def ours(jumper: Jumper, designs) -> tuple[float, float, int, int]:
    """(CPU seconds, of them inside the engine's rollout, kept steps, simulated steps)."""
    kept, cost = 0, 0.0
    with counted_steps() as count:
        for first in range(0, len(designs), GROUP):
            t = time.process_time()
            results = jumper.run_many(designs[first:first + GROUP])
            cost += time.process_time() - t
            kept += sum(outcome.steps for outcome, _ in results)
    return cost, count["inside"], kept, count["steps"]


def main(n: int, rounds: int, overrides: list[str]) -> None:
    designs = grid_sample(n, seed=99)
    traces = collect(n, 99, *overrides)
    setups = {}
    for name, extra in (("before", BEFORE), ("after", overrides)):
        spec = jump_spec("sim=mujoco", *extra)
        jumper = Jumper(spec)
        setups[name] = (jumper, Replay(jumper.engine), spec.physics.settings.profiler)
    res = {name: {"ours": [], "inside": [], "floor": []} for name in setups}
    for _ in range(rounds):
        for name, (jumper, replay, profiler) in setups.items():
            set_profiler(profiler)
            cost, inside, kept, simulated = ours(jumper, designs)
            t = time.process_time()
            _, steps, err = replay.run(traces)
            floor = (time.process_time() - t) / steps
            assert steps == kept and err == 0.0, (steps, kept, err)  # the replay is the pipeline's trajectory
            for key, value in (("ours", cost / kept), ("inside", inside / kept), ("floor", floor)):
                res[name][key].append(value * 1e6)
    set_profiler(False)
    print(f"{n} designs, {kept / n:.0f} kept steps per design ({simulated / kept:.3f}x simulated), {rounds} rounds, "
          f"groups of {GROUP}; after = defaults {' '.join(overrides)}")
    print(f"{'':7s} {'floor':>6s} {'ours':>6s} {'ours/floor':>10s} {'in rollout':>14s} {'Python':>12s} "
          f"{'ms/design':>9s}   (us per kept step)")
    for name, r in res.items():
        o, i, f = (np.array(r[k]) for k in ("ours", "inside", "floor"))
        print(f"{name:7s} {np.median(f):6.2f} {np.median(o):6.2f} {np.median(o / f):10.2f} "
              f"{np.median(i):6.2f} ({np.median(i / f):.2f}x) {np.median(o - i):5.2f} ({np.median((o - i) / f):.2f}x) "
              f"{np.median(o) * kept / n / 1e3:9.2f}")
    a, b = (np.array(res[k]["ours"]) for k in ("after", "before"))
    fa, fb = (np.array(res[k]["floor"]) for k in ("after", "before"))
    print(f"after / before within each round: ours {np.median(a / b):.3f}, floor {np.median(fa / fb):.3f}")


if __name__ == "__main__":
    args = sys.argv[1:]
    n = int(args.pop(0)) if args and args[0].isdigit() else 300
    rounds = int(args.pop(0)) if args and args[0].isdigit() else 5
    main(n, rounds, args)
