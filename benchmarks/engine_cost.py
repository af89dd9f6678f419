"""Cost per design of each engine on the same designs, measured in one run (process CPU time).

Designs go to `Jumper.run_many` in groups of GROUP, as a sweep's chunks do (MuJoCo runs the wire
natively and its designs side by side); engines alternate group by group, so machine load hits all
alike. "mujoco-python" is MuJoCo driven by the Python wire torques and PD, as for the eq1 models.

    .venv/bin/python benchmarks/engine_cost.py [n_designs] [dt]
"""

from __future__ import annotations

import sys
import time

from pipeline.sim.engine.mujoco_engine import MuJoCoEngine
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config, jump_spec
from tests.test_jump import grid_sample

GROUP = 100


def jumpers(dt: float) -> dict[str, Jumper]:
    out = {e: Jumper(jump_spec(f"sim={e}", f"sim.dt={dt}")) for e in ("pybullet", "mujoco", "ode")}
    cfg = jump_config("sim=mujoco", f"sim.dt={dt}")
    out["mujoco-python"] = Jumper(run_spec(cfg), engine=MuJoCoEngine(run_spec(cfg).physics))
    return out


def main(n: int, dt: float) -> None:
    designs = grid_sample(n, seed=99)
    engines = jumpers(dt)
    cost = dict.fromkeys(engines, 0.0)
    steps = dict.fromkeys(engines, 0)
    for first in range(0, n, GROUP):
        group = designs[first:first + GROUP]
        for name, jumper in engines.items():
            start = time.process_time()
            results = jumper.run_many(group)
            cost[name] += time.process_time() - start
            steps[name] += sum(outcome.steps for outcome, _ in results)
    print(f"{n} designs, dt {dt * 1e3:g} ms")
    for name in engines:
        print(f"{name:13s} {cost[name] / n * 1e3:6.2f} ms/design  {cost[name] / max(steps[name], 1) * 1e6:6.2f}"
              f" us/step  ({steps[name] / n:.0f} steps/design)  -> paper grid on 2 cores ~"
              f"{194_481 * cost[name] / n / 2 / 60:.1f} min")
    for jumper in engines.values():
        jumper.close()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300, float(sys.argv[2]) if len(sys.argv) > 2 else 0.001)
