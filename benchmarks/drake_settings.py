"""Drake's settings measured as conf/sim/drake.yaml chose them: per setting (command-line overrides, one
setting a line), the four cluster means' outcomes at 1 ms, the deepest pass beyond a joint stop over those
jumps, standing still for 1 s with T = 0 (CoM drift, sinking), the energy audit at 0.1 ms and the CPU time
per jump.

    .venv/bin/python benchmarks/drake_settings.py ["sim.drake.solver=tamsi sim.drake.stiffness=1e7" ...]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from pipeline.sim.jumper import Jumper, simulate
from tests.conftest import jump_spec
from tests.test_jump import CLUSTERS

SETTINGS = ["", "sim.drake.solver=tamsi", "sim.drake.solver=lagged", "sim.drake.solver=similar",
            "sim.drake.contact=hydroelastic"]


def measure(overrides: list[str]) -> str:
    spec = jump_spec("sim=drake", *overrides)
    robot = spec.robot
    jumper = Jumper(spec)
    parts, beyond, seconds = [], 0.0, 0.0
    for cluster in sorted(CLUSTERS):
        start = time.process_time()
        outcome, traj = jumper.run(CLUSTERS[cluster], record=True)
        seconds += time.process_time() - start
        theta = np.asarray(traj.q)[:, 3:]
        beyond = max(beyond, float(np.degrees(np.maximum(theta - robot.stop_upper, robot.stop_lower - theta)).max()))
        parts.append(f"{outcome.category} {outcome.height:.1f}")
    jumper.close()
    still = Jumper(jump_spec("sim=drake", *overrides, "actuator.tension=0", "sim.early_stop=false", "sim.max_time=1.0"))
    _, traj = still.run(spec.design(), record=True)
    still.close()
    z = np.asarray(traj.q)[:, 1]
    drift = float(np.abs(np.asarray(traj.q)[:, :2] - np.asarray(traj.q)[0, :2]).max())
    audit, _ = simulate(jump_spec("sim=drake", *overrides, "sim.dt=0.0001").with_design(CLUSTERS[1]))
    return (f"{' '.join(overrides) or 'defaults'}: {'; '.join(parts)} | stops {beyond:.2f} deg | standing drift "
            f"{drift * 1e3:.4f} mm, sinks {(z[0] - z.min()) * 1e3:.4f} mm | audit excess "
            f"{audit.energy_excess / audit.wire_work:+.3f}, tendon/wire {audit.tendon_work / audit.wire_work:.3f} | "
            f"{seconds / 4 * 1e3:.0f} ms/jump")


def main(settings: list[str]) -> None:
    for line in settings:
        print(measure(line.split()), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or SETTINGS)
