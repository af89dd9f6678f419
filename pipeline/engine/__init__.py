"""Physics engines behind one small interface, so the jump logic never names an engine.

An engine holds one robot in the sagittal plane with generalised coordinates
q = (x, z, psi, theta1, theta2, theta3) (see `pipeline.robot`). The jump loop resets it, reads the
state, applies hip/knee/ankle torques for one step and asks which links touch the ground.
"""

from __future__ import annotations

from typing import Protocol

from pipeline.config import SimConfig
from pipeline.robot import Robot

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


class EngineUnavailable(RuntimeError):
    """The engine's library is missing; the message says how to install it."""


def make_engine(robot: Robot, sim: SimConfig) -> Engine:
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
        from pipeline.engine.mujoco_engine import MuJoCoEngine

        return MuJoCoEngine(robot, sim)
    if sim.engine == "ode":
        from pipeline.engine.ode_engine import OdeEngine, load_ode

        load_ode()  # raises EngineUnavailable with the install line if ODE's bindings are missing
        return OdeEngine(robot, sim)
    raise EngineUnavailable(f"sim.engine={sim.engine}: unknown engine (known: pybullet, mujoco, ode)")
