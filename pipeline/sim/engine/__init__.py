"""Physics engines behind one small interface, so the jump logic never names an engine.

An engine holds one robot in the sagittal plane with generalised coordinates
q = (x, z, psi, theta1, theta2, theta3) (see `pipeline.model.robot`). The Python jump loop resets it, reads
the state, applies hip/knee/ankle torques for one step and asks which links touch the ground; an engine
may fuse those per-step calls into one `advance(torques, tolerance)` (pybullet does). An engine that
models the wire itself (`NativeWire`, MuJoCo) instead runs whole blocks of steps for many designs.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from pipeline.config import SimConfig, TendonModel
from pipeline.model.robot import Point, Robot

State = tuple[float, float, float, float, float, float]


class Contacts(Protocol):
    foot: bool  # the foot touches the ground
    body: bool  # trunk, actuator, thigh or shank touches the ground (a fall)
    depth: float  # deepest penetration [m] (>= 0)


class Engine(Protocol):
    def reset(self, q: State) -> None:
        """Place the robot at q, at rest, and forget all history (contacts, warm starts)."""

    def read(self) -> tuple[State, State]:
        """(q, qd) now."""

    def step(self, torques: tuple[float, float, float]) -> None:
        """Apply the joint torques for exactly one timestep and advance."""

    def contacts(self, tolerance: float) -> Contacts:
        """Ground contacts found by the last step, counting points closer than `tolerance` [m]."""

    def close(self) -> None: ...


class WireBlock(NamedTuple):
    """n steps of k designs run by a `NativeWire` engine, each from its state k0. q, qd: states
    k0+1..k0+n (k x n x 6); wire_length: states k0..k0+n-1 (k x n) [m]; wire_torque: the wire's
    joint torques applied in each step (k x n x 3) [Nm]."""

    q: np.ndarray
    qd: np.ndarray
    wire_length: np.ndarray
    wire_torque: np.ndarray


@runtime_checkable
class NativeWire(Protocol):
    """An engine that models the wire itself (a tendon through the four wire points under a
    commanded tension) and the PD of Section 3.1, and runs many steps of up to `capacity` designs
    ("slots") per call without Python. A slot's state is all its future depends on."""

    capacity: int

    def set_pulleys(self, p1a: Point, p2a: Point, slot: int = 0) -> None:
        """Move the wire's pulleys of a slot to a design's P1a, P2a (Sigma0 at theta = 0) [m]."""

    def start(self, q: State, slot: int = 0) -> None:
        """Place a slot's robot at q, at rest."""

    def state(self, slot: int = 0) -> tuple[State, State]:
        """A slot's (q, qd) now."""

    def rollout(self, slots: list[int], tensions: np.ndarray) -> WireBlock:
        """Advance the slots tensions.shape[1] steps, step s of slot slots[i] with wire tension
        tensions[i, s] [N]."""

    def checkpoint(self, slots: list[int]) -> np.ndarray:
        """The slots' states, for `restore`."""

    def restore(self, slots: list[int], checkpoint: np.ndarray) -> None: ...


class EngineUnavailable(RuntimeError):
    """The engine's library is missing; the message says how to install it."""


def make_engine(robot: Robot, sim: SimConfig, model: TendonModel | None = None, capacity: int = 1) -> Engine:
    """The engine `sim.engine`; for the energy-consistent `wire` model an engine that can run the wire
    natively (MuJoCo) does so, with room for `capacity` designs side by side."""
    if sim.engine == "pybullet":
        from pipeline.sim.engine.pybullet_engine import PyBulletEngine

        return PyBulletEngine(robot, sim)
    if sim.engine == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError as err:
            raise EngineUnavailable(
                f"sim.engine=mujoco: the mujoco package is not installed ({err}); pip install .[mujoco]"
            ) from err
        from pipeline.sim.engine.mujoco_engine import MuJoCoEngine, MuJoCoWireEngine

        if model is TendonModel.wire:
            return MuJoCoWireEngine(robot, sim, capacity)
        return MuJoCoEngine(robot, sim)
    if sim.engine == "ode":
        from pipeline.sim.engine.ode_engine import OdeEngine, load_ode

        load_ode()  # raises EngineUnavailable with the install line if ODE's bindings are missing
        return OdeEngine(robot, sim)
    raise EngineUnavailable(f"sim.engine={sim.engine}: unknown engine (known: pybullet, mujoco, ode)")
