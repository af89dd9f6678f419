"""Cost per design of each engine on the same designs, measured in one run (process CPU time).

    .venv/bin/python benchmarks/engine_cost.py [n_designs] [dt]
"""

from __future__ import annotations

import sys
import time

from pipeline.jump import Jumper
from tests.conftest import jump_config
from tests.test_jump import grid_sample

ENGINES = ("pybullet", "mujoco", "ode")


def main(n: int, dt: float) -> None:
    designs = grid_sample(n, seed=99)
    jumpers = {e: Jumper(jump_config(f"sim={e}", f"sim.dt={dt}")) for e in ENGINES}
    cost = dict.fromkeys(ENGINES, 0.0)
    steps = dict.fromkeys(ENGINES, 0)
    for design in designs:  # alternate engines design by design: machine load hits all alike
        for engine, jumper in jumpers.items():
            start = time.process_time()
            outcome, _ = jumper.run(design)
            cost[engine] += time.process_time() - start
            steps[engine] += outcome.steps
    print(f"{n} designs, dt {dt * 1e3:g} ms")
    for engine in ENGINES:
        print(f"{engine:9s} {cost[engine] / n * 1e3:6.2f} ms/design  {cost[engine] / max(steps[engine], 1) * 1e6:6.2f}"
              f" us/step  ({steps[engine] / n:.0f} steps/design)  -> paper grid on 2 cores ~"
              f"{194_481 * cost[engine] / n / 2 / 60:.1f} min")
    for jumper in jumpers.values():
        jumper.close()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100, float(sys.argv[2]) if len(sys.argv) > 2 else 0.001)
