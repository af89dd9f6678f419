"""`sim`: the engine and its numerics. The engine-independent keys are declared here; each engine with
settings of its own adds its block `sim.<name>` from its row of the registry (`pipeline.config.engines`)."""

from __future__ import annotations

from dataclasses import field, make_dataclass
from typing import Any

from pipeline.config.engines import ENGINES, EngineName
from pipeline.config.rules import MISSING, at_least, between, checked, free, greater, require


def _validate(self: Any, prefix: str) -> None:
    require(self.max_time / self.dt <= 1e8, f"{prefix}max_time", self.max_time, f"needs more than 1e8 steps at "
            f"{prefix}dt={self.dt:g}", also=[(f"{prefix}dt", self.dt, f"needs more than 1e8 steps to reach "
                                               f"{prefix}max_time={self.max_time:g}")])


def block(sim: Any, engine: str | None = None) -> Any:
    """The settings block of `engine` (default: the selected one) in a sim config, or None."""
    entry = ENGINES[str(engine or sim.engine)]
    return getattr(sim, entry.name) if entry.settings is not None else None


SimConfig = make_dataclass("SimConfig", [
    ("engine", EngineName, checked(EngineName("pybullet"), free())),
    ("dt", float, checked(MISSING, between(0, 0.01, " s", lo_open=True))),
    ("max_time", float, checked(MISSING, greater(0, " s"))),
    ("gravity", float, checked(MISSING, greater(0, " m/s^2"))),
    ("friction", float, checked(MISSING, at_least(0))),  # Coulomb mu, links on the ground
    ("restitution", float, checked(MISSING, between(0, 1))),
    ("solver_iterations", int, checked(MISSING, at_least(1))),
    ("max_joint_velocity", float, checked(MISSING, greater(0, " rad/s"))),  # pybullet's clamp
    ("slider_mass", float, checked(MISSING, greater(0, " kg"))),  # pybullet's planar sliders
    ("early_stop", bool, checked(True, free())),  # end a run once its outcome is decided
    *((e.name, e.settings, field(default_factory=e.settings)) for e in ENGINES.values() if e.settings is not None),
], namespace={"validate": _validate, "__doc__": "The engine and its numerics (conf/sim/<engine>.yaml)."})
SimConfig.__module__ = __name__  # pickles by name, like any class of this module
