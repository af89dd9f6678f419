"""Drake's cost per jump beside pybullet's, measured in one run (process CPU time): the same designs in both
engines, alternating group by group so machine load hits both alike; Drake's share inside its own step
(`ExecuteForcedEvents`), and the same steps taken through a `Simulator` (`FixValue` + `AdvanceTo` every
step), the usual way to drive a plant from Python, for the ratio.

    .venv/bin/python benchmarks/drake_cost.py [n_designs]
"""

from __future__ import annotations

import sys
import time

from pydrake.systems.analysis import Simulator

from pipeline.sim.engine.drake_engine import DrakeEngine
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_jump import grid_sample

GROUP = 25


class SimulatorStepped(DrakeEngine):
    """The same plant stepped by a `Simulator`, its actuation input fixed anew every step."""

    def __init__(self, sim):
        super().__init__(sim)
        self._simulator = Simulator(self.diagram, self.context)
        self._simulator.Initialize()

    def _update(self, torques):
        self.plant.get_actuation_input_port().FixValue(self._plant_context, list(torques))
        self._simulator.AdvanceTo(self.context.get_time() + self.dt)


def main(n: int) -> None:
    designs = grid_sample(n, seed=99)
    spec = jump_spec("sim=drake")
    engines = {"pybullet": Jumper(jump_spec("sim=pybullet")), "drake": Jumper(spec),
               "drake-simulator": Jumper(spec, engine=SimulatorStepped(spec.physics))}
    inside = {"seconds": 0.0, "heights": 0.0}
    original, measure = DrakeEngine._update, DrakeEngine._measure

    def counted(self, torques):
        start = time.process_time()
        original(self, torques)
        inside["seconds"] += time.process_time() - start

    def measured(self, q):
        start = time.process_time()
        measure(self, q)
        inside["heights"] += time.process_time() - start

    cost, steps = dict.fromkeys(engines, 0.0), dict.fromkeys(engines, 0)
    for first in range(0, n, GROUP):
        group = designs[first:first + GROUP]
        for name, jumper in engines.items():
            if name == "drake":
                DrakeEngine._update, DrakeEngine._measure = counted, measured
            start = time.process_time()
            results = jumper.run_many(group)
            cost[name] += time.process_time() - start
            DrakeEngine._update, DrakeEngine._measure = original, measure
            steps[name] += sum(outcome.steps for outcome, _ in results)
    print(f"{n} designs, dt 1 ms, {time.strftime('%Y-%m-%d')}")
    for name in engines:
        print(f"{name:16s} {cost[name] / n * 1e3:7.1f} ms/jump  {cost[name] / max(steps[name], 1) * 1e6:6.1f} us/step"
              f"  ({steps[name] / n:.0f} steps/jump)  {cost[name] / cost['pybullet']:5.1f} x pybullet")
    print(f"drake: {inside['seconds'] / cost['drake']:.0%} of its time in Drake's update, "
          f"{inside['heights'] / cost['drake']:.0%} in the corners' heights; 256 runs ~{256 * cost['drake'] / n:.0f} s "
          "on one core")
    for jumper in engines.values():
        jumper.close()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 100)
