"""What the MuJoCo benchmarks share (not a benchmark itself): the steps a native engine simulates and the
CPU time of its `rollout` calls; the pipeline's kept trajectories, and replaying them bare through
`mujoco.rollout`, one call per design with no Python per step and nothing past the stop (MuJoCo's own
cost for the same work; with the warm start off it reproduces the pipeline's states bit for bit)."""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import RunSpec
from tests.conftest import jump_spec
from tests.test_jump import grid_sample


@contextlib.contextmanager
def counted_steps() -> Iterator[dict]:
    """{"steps": simulated steps, "inside": CPU seconds in `rollout`} of every native engine while open."""
    original = MuJoCoWireEngine.rollout
    count = {"steps": 0, "inside": 0.0}

    def counting(self, slots, tensions, torques=None, flight=None):
        count["steps"] += tensions.shape[0] * tensions.shape[1]
        t = time.process_time()
        block = original(self, slots, tensions, torques, flight)
        count["inside"] += time.process_time() - t
        return block

    MuJoCoWireEngine.rollout = counting
    try:
        yield count
    finally:
        MuJoCoWireEngine.rollout = original


@dataclass
class Trace:
    spec: RunSpec  # the design's run
    tension: np.ndarray  # [N] per kept step; len = steps kept
    q: np.ndarray  # states 1..steps (steps x 6), the pipeline's own


def mujoco_jumper(*overrides: str) -> Jumper:
    return Jumper(jump_spec("sim=mujoco", *overrides))


def collect(n: int, seed: int = 99, *overrides: str) -> list[Trace]:
    """The kept trajectories of the simulable designs among `grid_sample(n, seed)`."""
    jumper = mujoco_jumper(*overrides)
    designs = grid_sample(n, seed)
    traces = []
    for design, (_, trajectory) in zip(designs, jumper.run_many(designs, record=True), strict=True):
        if trajectory is None:  # degenerate geometry: not simulated
            continue
        # rows 0..k-1 of the recording are the states steps start from; q_end is state k
        traces.append(Trace(jumper.spec.with_design(design), np.array(trajectory.tension),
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
            self.engine.load(0, tr.spec)  # slot 0's model is `engine.model`: this run's pulleys and friction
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
