"""How pybullet's solver iteration count moves outcomes and jump heights, and what it costs per step:
every count against 400 iterations on the same designs (process CPU time per step).

    .venv/bin/python benchmarks/solver_iterations.py [n_designs]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_jump import grid_sample

COUNTS = (400, 200, 100, 50, 25, 10)


def main(n: int) -> None:
    designs = grid_sample(n, seed=7)
    reference = None
    for count in COUNTS:
        jumper = Jumper(jump_spec(f"sim.solver_iterations={count}"))
        start = time.process_time()
        outcomes = [o for o, _ in jumper.run_many(designs)]
        cost = time.process_time() - start
        jumper.close()
        reference = outcomes if reference is None else reference
        same = sum(a.category == b.category for a, b in zip(outcomes, reference, strict=True))
        moved = [abs(a.height - b.height) for a, b in zip(outcomes, reference, strict=True)
                 if a.lifted_off and b.lifted_off]
        steps = sum(o.steps for o in outcomes)
        print(f"{count:4d} iterations: {cost / steps * 1e6:6.2f} us/step, same category as 400: {same}/{n}, "
              f"height change max {max(moved):.3f} mm, median {np.median(moved):.3f} mm")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 150)
