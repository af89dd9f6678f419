"""Physics engines behind one small interface, so the jump logic never names an engine.

An engine holds one robot in the sagittal plane with generalised coordinates
q = (x, z, psi, theta1, theta2, theta3) (see `pipeline.robot`). The jump loop resets it, reads the
state, applies hip/knee/ankle torques for one step and asks which links touch the ground.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np

from pipeline.config import SimConfig, TendonModel
from pipeline.robot import Point, Robot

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
    """A block of n steps run by a `NativeWire` engine from state k0. q, qd: states k0+1..k0+n
    (n x 6); wire_length, foot_low, body_low: states k0..k0+n (n + 1): the wire's length [m] and the
    lowest point of the foot and of the other links above the ground [m]; wire_torque: the wire's
    joint torques applied in each step (n x 3) [Nm]."""

    q: np.ndarray
    qd: np.ndarray
    wire_length: np.ndarray
    wire_torque: np.ndarray
    foot_low: np.ndarray
    body_low: np.ndarray


@runtime_checkable
class NativeWire(Protocol):
    """An engine that models the wire itself (a tendon through the four wire points under a
    commanded tension) and the PD of Section 3.1, and runs many steps per call without Python."""

    def set_pulleys(self, p1a: Point, p2a: Point) -> None:
        """Move the wire's pulleys to a design's P1a, P2a (Sigma0 at theta = 0) [m]."""

    def rollout(self, tensions: np.ndarray) -> WireBlock:
        """Advance len(tensions) steps, step s with wire tension tensions[s] [N]."""

    def checkpoint(self) -> object:
        """Everything `restore` needs to continue from now exactly as if nothing had been run since."""

    def restore(self, checkpoint: object) -> None: ...


class EngineUnavailable(RuntimeError):
    """The engine's library is missing; the message says how to install it."""


def make_engine(robot: Robot, sim: SimConfig, model: TendonModel | None = None) -> Engine:
    """The engine `sim.engine`; for the energy-consistent `wire` model an engine that can run the wire
    natively (MuJoCo) does so."""
    if sim.engine == "pybullet":
        from pipeline.engine.pybullet_engine import PyBulletEngine

        return PyBulletEngine(robot, sim)
    if sim.engine == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError as err:
            raise EngineUnavailable(
                f"sim.engine=mujoco: the mujoco package is not installed ({err}); pip install .[mujoco]"
            ) from err
        from pipeline.engine.mujoco_engine import MuJoCoEngine, MuJoCoWireEngine

        return MuJoCoWireEngine(robot, sim) if model is TendonModel.wire else MuJoCoEngine(robot, sim)
    if sim.engine == "ode":
        from pipeline.engine.ode_engine import OdeEngine, load_ode

        load_ode()  # raises EngineUnavailable with the install line if ODE's bindings are missing
        return OdeEngine(robot, sim)
    raise EngineUnavailable(f"sim.engine={sim.engine}: unknown engine (known: pybullet, mujoco, ode)")
