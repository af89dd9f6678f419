"""Our cost per simulated step vs. a bare pybullet loop on the same robot, measured in one run.

For each design of a grid sample, a proxy engine records the torques our jump loop applies; the bare
loop then resets the same client and replays exactly those torques with one
`setJointMotorControlArray` + `stepSimulation` per step (no state reads, no contacts, no Python
physics). Both go through the same contact-rich push-off and the same flight, so the ratio is our
overhead alone. A third loop adds only the two pybullet calls a closed loop cannot do without (one
getJointStates, one getContactPoints per step): the floor any pybullet-Python jump loop stands on. Runs
alternate design by design and are timed in process CPU time, so machine load hits all three alike.

    .venv/bin/python benchmarks/step_cost.py [n_designs]
"""

from __future__ import annotations

import sys
import time

from pipeline.sim.engine.pybullet_engine import SLIDERS, PyBulletEngine, pb
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config
from tests.test_jump import grid_sample


class RecordingEngine(PyBulletEngine):
    def advance(self, torques, tolerance):
        self.applied.append(torques)
        return super().advance(torques, tolerance)


def main(n: int) -> None:
    cfg = jump_config()
    engine = RecordingEngine(run_spec(cfg).physics)
    jumper = Jumper(run_spec(cfg), engine=engine)  # a given TorqueEngine: every run steps in Python on it
    body, client, joints = engine.body, engine.client, engine.joints[SLIDERS:]
    q0 = jumper.robot.crouch_pose()
    ours = bare = floor = 0.0
    steps = 0
    for design in grid_sample(n, seed=2024):
        engine.applied = []
        start = time.process_time()
        jumper.run(design)
        ours += time.process_time() - start
        applied = engine.applied
        steps += len(applied)
        start = time.process_time()
        engine.reset(q0)
        for tau in applied:
            pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=tau, physicsClientId=client)
            pb.stepSimulation(physicsClientId=client)
        bare += time.process_time() - start
        start = time.process_time()
        engine.reset(q0)
        for tau in applied:
            pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=tau, physicsClientId=client)
            pb.stepSimulation(physicsClientId=client)
            pb.getJointStates(body, engine.joints, physicsClientId=client)
            pb.getContactPoints(body, engine.ground, physicsClientId=client)
        floor += time.process_time() - start
    print(f"designs {n}, steps {steps} ({steps / n:.0f} per design), dt {jumper.spec.dt * 1e3:g} ms")
    print(f"ours  {ours / steps * 1e6:6.2f} us/step  {ours / n * 1e3:6.2f} ms/design")
    print(f"bare  {bare / steps * 1e6:6.2f} us/step  {bare / n * 1e3:6.2f} ms/design")
    print(f"floor {floor / steps * 1e6:6.2f} us/step  (bare + the state read and contact query a closed loop needs)")
    print(f"ratio ours/bare {ours / bare:.3f}  (Python overhead {100 * (ours / bare - 1):.0f} %); "
          f"floor/bare {floor / bare:.3f}; ours/floor {ours / floor:.3f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
