"""Physics engines behind two explicit protocols, so the stepping loops never name an engine; which
engines exist, and their classes, is the registry's (`pipeline.config.engines`).

An engine holds one robot in the sagittal plane with generalised coordinates
q = (x, z, psi, theta1, theta2, theta3) (see `pipeline.model.robot`), built from a run's `Physics`.
- `TorqueEngine` (pybullet, ODE, MuJoCo with Python torques): the Python loop resets it and advances it
  one step at a time with hip/knee/ankle torques it computed itself.
- `NativeWireEngine` (MuJoCo's spatial tendon): the engine models the wire and the PD itself and runs
  whole blocks of steps for many designs ("slots") per call.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import NamedTuple, Protocol

import numpy as np

from pipeline.config import ENGINES, Engine
from pipeline.sim.spec import Physics, RunSpec

State = tuple[float, float, float, float, float, float]
Torques = tuple[float, float, float]


class Contacts(NamedTuple):
    """Ground contacts at one state."""

    foot: bool  # the foot touches the ground
    body: bool  # a link whose contact is a fall (`Robot.fall`: by default trunk, actuator, thigh, shank) touches
    depth: float  # deepest penetration [m] (>= 0)


NO_CONTACT = Contacts(False, False, 0.0)


class TorqueEngine(Protocol):
    def reset(self, q: State) -> None:
        """Place the robot at q, at rest, and forget all history (contacts, warm starts)."""

    def read(self) -> tuple[State, State]:
        """(q, qd) now."""

    def set_friction(self, mu: float) -> None:
        """Coulomb friction between every link and the ground from the next step on."""

    def step(self, torques: Torques) -> None:
        """Apply the joint torques for exactly one timestep and advance."""

    def contacts(self, tolerance: float) -> Contacts:
        """Ground contacts found by the last step, counting points closer than `tolerance` [m]."""

    def advance(self, torques: Torques, tolerance: float) -> tuple[State, State, bool, bool, float]:
        """`step`, `read` and `contacts` in one call, as the loop needs them every step: (q, qd, foot
        contact, body contact, depth), a plain tuple (cheaper than any object, once per step)."""

    def close(self) -> None: ...


class Stepped:
    """`advance` from `step`, `read` and `contacts`, for engines that cannot fuse them cheaper."""

    def advance(self: TorqueEngine, torques: Torques, tolerance: float) -> tuple[State, State, bool, bool, float]:
        self.step(torques)
        q, qd = self.read()
        contact = self.contacts(tolerance)
        return q, qd, contact.foot, contact.body, contact.depth


class WireBlock(NamedTuple):
    """n steps of k designs run by a `NativeWireEngine`, each from its state k0. q, qd: states
    k0+1..k0+n (k x n x 6); wire_length: states k0..k0+n-1 (k x n) [m]; wire_torque: the wire's
    joint torques applied in each step (k x n x 3) [Nm]; checkpoints: the engine's states k0+1..k0+n
    (k x n x ...), checkpoints[i, s] for `restore` of slot i at state k0+s+1 (a re-run from a step inside
    the block); wire_rate: dL/dt at states k0..k0+n-1 (k x n) [m/s]."""

    q: np.ndarray
    qd: np.ndarray
    wire_length: np.ndarray
    wire_torque: np.ndarray
    checkpoints: np.ndarray
    wire_rate: np.ndarray


class NativeWireEngine(Protocol):
    """An engine that models the wire itself (a tendon through the four wire points under a
    commanded tension) and the PD of Section 3.1, and runs many steps of up to `capacity` designs
    ("slots") per call without Python. A slot's state is all its future depends on."""

    capacity: int

    def load(self, slot: int, spec: RunSpec) -> None:
        """Give a slot a run's per-run settings: its wire points, its ground friction, and its robot's link
        masses, crouch and joint stops (what `Physics.engine_key(per_slot=True)` leaves out)."""

    def start(self, q: State, slot: int) -> None:
        """Place a slot's robot at q, at rest."""

    def state(self, slot: int) -> tuple[State, State]:
        """A slot's (q, qd) now."""

    def rollout(self, slots: list[int], tensions: np.ndarray, torques: np.ndarray | None = None,
                flight: np.ndarray | None = None) -> WireBlock:
        """Advance the slots tensions.shape[1] steps, step s of slot slots[i] with wire tension
        tensions[i, s] [N]. `torques` (one flag per slot, default all): whose wire torques are needed;
        the others' may be left zero (a loop reads the wire's work only up to lift-off). `flight` (one flag
        per slot, default none): the slot's run has lifted off, so its PD has the robot's flight gains."""

    def checkpoint(self, slots: list[int]) -> np.ndarray:
        """The slots' states, for `restore`."""

    def restore(self, slots: list[int], checkpoint: np.ndarray) -> None:
        """Put the slots back to states from `checkpoint` or a block's `checkpoints` (one row per slot)."""

    def close(self) -> None: ...


class EngineUnavailable(RuntimeError):
    """The engine's library is missing; the message says how to install it."""


def load_module(entry: Engine) -> ModuleType:
    """The engine's implementation module, its simulator imported (through its loader if it has one);
    EngineUnavailable, saying how to install it, if the simulator is missing."""
    try:
        module = importlib.import_module(entry.module)  # imports its library (quietly, where it prints)
        if entry.loader is not None:
            getattr(module, entry.loader)()
        else:  # the library itself, even when the module was imported before it went missing
            importlib.import_module(entry.library)
    except ImportError as err:
        raise EngineUnavailable(f"sim.engine={entry.name}: cannot import {entry.library} ({err}); "
                                f"{entry.install}") from err
    return module


def torque_engine(physics: Physics) -> TorqueEngine:
    """The engine `physics.engine`, driven by torques computed in Python."""
    entry = ENGINES[str(physics.engine)]
    return getattr(load_module(entry), entry.torque_engine)(physics)


def native_engine(physics: Physics, capacity: int) -> NativeWireEngine:
    """An engine that runs the energy-consistent wire itself, with room for `capacity` designs."""
    entry = ENGINES[str(physics.engine)]
    if entry.native_engine is None:
        raise EngineUnavailable(f"sim.engine={entry.name}: this engine cannot run the wire natively")
    return getattr(load_module(entry), entry.native_engine)(physics, capacity)
