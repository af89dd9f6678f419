"""Where the native MuJoCo loop's simulated-but-discarded steps come from (pipeline/sim/native.py).

Steps simulated per kept step (the steps up to each run's stop), split into those cut because a run's
plan was wrong inside a block (lift-off or the stroke's end: the states after the first wrong step are
dropped, the run goes on from there in the next block) and those past a run's stop (its last block runs
to the end). Designs: `grid_sample(n, seed=99)` through `Jumper.run_many` in groups of 100.

    PYTHONPATH=. .venv/bin/python benchmarks/native_waste.py [n_designs]
"""

from __future__ import annotations

import sys

import numpy as np

import pipeline.sim.native as native
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_config
from tests.test_jump import grid_sample

GROUP = 100


def main(n: int) -> None:
    counts = {"simulated": 0, "cut": 0}
    advance = native._advance

    def counting(engine, bank, wires, robot, rules, slots, steps):
        before = np.array([bank.logs[s].n for s in slots])
        may_stop = advance(engine, bank, wires, robot, rules, slots, steps)
        after = np.array([bank.logs[s].n for s in slots])
        counts["simulated"] += len(slots) * steps
        counts["cut"] += int((steps - (after - before)).sum())
        return may_stop

    native._advance = counting
    try:
        jumper = Jumper(jump_config("sim=mujoco"))
        designs = grid_sample(n, seed=99)
        kept = sum(o.steps for first in range(0, n, GROUP) for o, _ in jumper.run_many(designs[first:first + GROUP]))
    finally:
        native._advance = advance
    past = counts["simulated"] - counts["cut"] - kept
    print(f"{n} designs, block {native.BLOCK}: {kept / n:.0f} kept steps per design, simulated / kept "
          f"{counts['simulated'] / kept:.3f} = 1 + {counts['cut'] / kept:.3f} (cut at a wrong plan) "
          f"+ {past / kept:.3f} (past the stop)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
