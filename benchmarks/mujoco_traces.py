"""Shared by the MuJoCo speed benchmarks (issue 15): the pipeline's kept trajectories, and replaying
them bare through `mujoco.rollout`.

`collect` runs designs through the native MuJoCo path (`Jumper.run_many`, recording) and keeps,
per design, its pulleys, the number of steps its run kept (up to its stop) and the wire tension of each
of those steps. `replay` runs exactly those steps again in C, one `mujoco.rollout` call per design on
one compiled model, with no Python per step and nothing simulated past the stop: MuJoCo's own cost
for the same work, the floor of any stepping loop around it. With the warm start off a step depends
on (time, qpos, qvel) alone, so the replay reproduces the pipeline's states bit for bit.

Not a benchmark itself; see mujoco_floor.py, mujoco_levers.py, mujoco_batching.py.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from pipeline.model.design import design_points
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_config
from tests.test_jump import grid_sample


@dataclass
class Trace:
    p1a: tuple[float, float]
    p2a: tuple[float, float]
    tension: np.ndarray  # [N] per kept step; len = steps kept
    q: np.ndarray  # states 1..steps (steps x 6), the pipeline's own


def mujoco_jumper(*overrides: str) -> Jumper:
    return Jumper(jump_config("sim=mujoco", *overrides))


def collect(n: int, seed: int = 99, *overrides: str) -> list[Trace]:
    """The kept trajectories of the simulable designs among `grid_sample(n, seed)`."""
    jumper = mujoco_jumper(*overrides)
    designs = grid_sample(n, seed)
    traces = []
    for design, (_, trajectory) in zip(designs, jumper.run_many(designs, record=True), strict=True):
        if trajectory is None:  # degenerate geometry: not simulated
            continue
        # rows 0..k-1 of the recording are the states steps start from; q_end is state k
        traces.append(Trace(*design_points(design), np.array(trajectory.tension),
                            np.array([*trajectory.q[1:], trajectory.q_end])))
    jumper.close()
    return traces


class Replay:
    """Bare replays of traces on one engine's compiled model (slot 0)."""

    def __init__(self, engine: MuJoCoWireEngine):
        self.engine = engine
        self.model = engine.model
        self.data = mujoco.MjData(self.model)
        self.pool = rollout.Rollout(nthread=0)
        self.q0 = np.array(engine.robot.crouch_pose())
        self.crouch = np.array(engine.robot.crouch)
        self.size = 1 + self.model.nq + self.model.nv

    def run(self, traces: list[Trace]) -> tuple[float, int, float]:
        """(thread CPU seconds inside rollout, steps, max |q - pipeline q|) over all traces."""
        m, cost, steps, err = self.model, 0.0, 0, 0.0
        for tr in traces:
            self.engine._move_sites(m, {1: tr.p1a, 2: tr.p2a})
            k = len(tr.tension)
            ctrl = np.empty((1, k, m.nu))
            ctrl[0, :, 0], ctrl[0, :, 1:] = -tr.tension, self.crouch
            start = np.zeros((1, self.size))
            start[0, 1:1 + m.nq] = self.q0
            state = np.empty((1, k, self.size))
            t = time.thread_time()
            self.pool.rollout([m], [self.data], start, ctrl, control_spec=mujoco.mjtState.mjSTATE_CTRL.value,
                              skip_checks=True, nstep=k, initial_warmstart=None, state=state)
            cost += time.thread_time() - t
            steps += k
            err = max(err, float(np.abs(state[0, :, 1:1 + m.nq] - tr.q).max()))
        return cost, steps, err
