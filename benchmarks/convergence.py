"""Timestep convergence: jump height, lift-off time and energy excess against dt, on the four Table 2
cluster means and a few grid designs. The default dt in conf/sim/*.yaml is chosen from this table.

    .venv/bin/python benchmarks/convergence.py [sim=pybullet|mujoco|ode] [more overrides]
"""

from __future__ import annotations

import sys

from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_jump import CLUSTERS, grid_sample

DTS = (0.002, 0.001, 0.0005, 0.00025, 0.0001)


def main(overrides: list[str]) -> None:
    designs = {f"cluster {k}": d for k, d in CLUSTERS.items()}
    designs.update({f"grid {i}": d for i, d in enumerate(grid_sample(4, seed=5))})
    results = {}
    for dt in DTS:
        jumper = Jumper(jump_spec(*overrides, f"sim.dt={dt}"))
        results[dt] = {name: jumper.run(d)[0] for name, d in designs.items()}
        jumper.close()
    ref = results[DTS[-1]]
    print(f"overrides: {' '.join(overrides) or '(defaults)'}; reference dt = {DTS[-1] * 1e3:g} ms")
    print(f"{'design':10s} {'dt [ms]':>7s} {'category':12s} {'height':>7s} {'d height':>8s} {'lift-off':>8s} "
          f"{'excess':>8s} {'excess/W':>8s}")
    for name in designs:
        for dt in DTS:
            o = results[dt][name]
            print(f"{name:10s} {dt * 1e3:7.2f} {o.category:12s} {o.height:7.1f} {o.height - ref[name].height:+8.1f} "
                  f"{o.t_liftoff * 1e3:8.1f} {o.energy_excess * 1e3:+8.1f} "
                  f"{100 * o.energy_excess / o.wire_work if o.wire_work else float('nan'):+7.1f}%")
    for dt in DTS:
        errs = [abs(results[dt][n].height - ref[n].height) for n in designs]
        same = sum(results[dt][n].category == ref[n].category for n in designs)
        print(f"dt {dt * 1e3:5.2f} ms: max |height - ref| {max(errs):5.1f} mm, mean {sum(errs) / len(errs):5.1f} mm, "
              f"same category as ref {same}/{len(designs)}")


if __name__ == "__main__":
    main(sys.argv[1:])
