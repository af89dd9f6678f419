"""The physics engines this pipeline can run: one `Engine` row each, the only list of them.

Everything that depends on the engine reads its row: the config schema (`sim.engine`'s choices and the
settings block `sim.<name>`), the engine factory and the library check (`pipeline.sim.engine`), the cache
keys and the reports (the library's version). docs/extending.md walks through adding one.
"""

from __future__ import annotations

import importlib.metadata
import subprocess
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from pipeline.config.rules import (
    Rule,
    at_least,
    between,
    checked,
    free,
    greater,
    items,
    one_of,
    optional,
    require,
)


def package_version(name: str) -> Callable[[], str]:
    """A version probe for a Python distribution."""
    def probe() -> str:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return "not installed"
    return probe


def debian_version(packages: str) -> str:
    """`name=version;` of installed Debian packages (empty if none; 'unknown' without dpkg)."""
    try:
        return subprocess.run(["dpkg-query", "-W", "-f=${Package}=${Version};", *packages.split()],
                              capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"


MJCF_FLAGS = ("constraint", "equality", "frictionloss", "limit", "contact", "spring", "damper", "gravity",
              "clampctrl", "warmstart", "filterparent", "actuation", "refsafe", "sensor", "midphase", "eulerdamp",
              "autoreset", "nativeccd", "island")
SOLIMP = Rule("[dmin, dmax, width, midpoint, power] with dmin, dmax, midpoint in (0, 1), width > 0, power >= 1",
              lambda v: isinstance(v, list | tuple) and len(v) == 5 and all(isinstance(x, int | float) for x in v)
              and 0 < v[0] < 1 and 0 < v[1] < 1 and v[2] > 0 and 0 < v[3] < 1 and v[4] >= 1,
              [0.99, 0.999, 0.001, 0.5, 0.5])


@dataclass
class MujocoSettings:
    """`sim.mujoco`: MuJoCo's own numerics (conf/sim/mujoco.yaml gives each value's reason)."""

    integrator: str = checked("Euler", one_of(("Euler", "RK4", "implicit", "implicitfast")))
    solref_timeconst: float | None = checked(None, optional(greater(0, " s")))  # null: 2 dt
    solref_dampratio: float = checked(1.0, greater(0))
    solimp: list[float] = checked(None, SOLIMP, factory=lambda: [0.99, 0.999, 0.001, 0.5, 2.0])
    limit_margin: float = checked(1e-6, at_least(0, " rad"))
    cone: str = checked("pyramidal", one_of(("pyramidal", "elliptic")))
    detect_margin: float = checked(0.001, at_least(0, " m"))
    solver_tolerance: float = checked(1e-10, at_least(0))
    warmstart: bool = checked(False, free())
    ground_pairs: bool = checked(True, free())  # explicit ground-box pairs instead of the broad phase
    disable: list[str] = checked(None, items(one_of(MJCF_FLAGS), distinct=True),
                                 factory=lambda: ["spring", "damper", "equality", "frictionloss", "island"])
    profiler: bool = checked(False, free())  # MuJoCo's timers (timing only, not physics)

    def time_constant(self, dt: float) -> float:
        """The contact and joint-limit time constant [s] at timestep dt: MuJoCo integrates none below 2 dt."""
        return 2.0 * dt if self.solref_timeconst is None else max(self.solref_timeconst, 2.0 * dt)

    def effective(self, key: str, dt: float) -> object:
        """The value MuJoCo uses for a key of this block at timestep dt (a null means a derived value)."""
        return self.time_constant(dt) if key == "solref_timeconst" else getattr(self, key)


def check_mujoco(sim: Any, run: Any) -> None:
    require(sim.restitution == 0, "sim.restitution", sim.restitution,
            "must be 0 with sim.engine=mujoco (MuJoCo has no restitution)",
            also=[("sim.engine", sim.engine, f"has no restitution: sim.restitution={sim.restitution:g} must be 0")])
    why = "MuJoCo then runs designs side by side, and a warm start would make results depend on the batch"
    require(not sim.mujoco.warmstart or str(run.tendon.model) != "wire", "sim.mujoco.warmstart",
            sim.mujoco.warmstart, f"must be false with tendon=wire: {why}",
            also=[("tendon.model", run.tendon.model, f"needs sim.mujoco.warmstart=false: {why}")])


@dataclass
class OdeSettings:
    """`sim.ode`: ODE's own numerics (conf/sim/ode.yaml gives each value's reason)."""

    erp: float = checked(0.2, between(0, 1, lo_open=True))  # hinges and the Plane2D joint
    cfm: float = checked(1e-9, at_least(0))
    stop_erp: float = checked(0.2, between(0, 1, lo_open=True))
    stop_cfm: float = checked(1e-9, at_least(0))
    stop_margin: float = checked(1e-6, between(0, 1e-3, " rad"))  # the stops sit this far inside the robot's
    contact_erp: float = checked(0.2, between(0, 1, lo_open=True))
    contact_cfm: float = checked(1e-9, at_least(0))
    contact_surface_layer: float = checked(0.0, at_least(0, " m"))
    max_contacts: int = checked(4, at_least(1))  # per box and step
    bounce_vel: float = checked(0.01, at_least(0, " m/s"))  # with restitution > 0: slower impacts stick


@dataclass
class DrakeSettings:
    """`sim.drake`: Drake's own numerics (conf/sim/drake.yaml gives each value's reason)."""

    solver: str = checked("sap", one_of(("sap", "tamsi", "lagged", "similar")))  # the discrete contact approximation
    contact: str = checked("point", one_of(("point", "hydroelastic")))
    stiffness: float = checked(1e8, greater(0, " N/m"))  # point contact, robot against ground
    dissipation: float = checked(10.0, at_least(0, " s/m"))  # Hunt-Crossley: tamsi, lagged, similar
    relaxation_time: float = checked(0.0, at_least(0, " s"))  # linear Kelvin-Voigt: sap
    hydroelastic_modulus: float = checked(1e8, greater(0, " Pa"))  # contact=hydroelastic
    resolution: float = checked(0.01, greater(0, " m"))  # contact=hydroelastic: the boxes' mesh size


def check_drake(sim: Any, run: Any) -> None:
    require(sim.restitution == 0, "sim.restitution", sim.restitution,
            "must be 0 with sim.engine=drake (Drake's contact has no restitution)",
            also=[("sim.engine", sim.engine, f"has no restitution: sim.restitution={sim.restitution:g} must be 0")])


@dataclass(frozen=True)
class Engine:
    """One engine as the rest of the pipeline needs to know it."""

    name: str
    module: str  # the implementation, in pipeline.sim.engine
    torque_engine: str  # its class driven by joint torques computed in Python (`TorqueEngine`)
    native_engine: str | None  # its class that runs the wire itself (`NativeWireEngine`), if any
    library: str  # the simulator's Python module
    install: str  # how a user gets it
    version: Callable[[], str]  # the library's version, for cache keys and reports
    settings: type | None = None  # the dataclass of `sim.<name>`
    loader: str | None = None  # a function of `module` that imports the library where `import` cannot
    check: Callable[[Any, Any], None] | None = None  # its rules on (sim config, the run's config)
    held_out: bool = False  # a judge only: no search runs in it, `optimize.verify` checks a winner there
    # CPU time per design [ms] at dt = 1 ms in one process, with Python torques and with the native wire, as
    # docs/performance.md measures it: what `pipeline.execution.cost` estimates a sweep from (None: unmeasured)
    design_ms: float | None = None
    native_ms: float | None = None

    @property
    def native_wire(self) -> bool:
        return self.native_engine is not None


ENGINES: dict[str, Engine] = {e.name: e for e in (
    Engine("pybullet", "pipeline.sim.engine.pybullet_engine", "PyBulletEngine", None, "pybullet",
           "pip install pybullet", package_version("pybullet"), design_ms=7.6),
    Engine("mujoco", "pipeline.sim.engine.mujoco_engine", "MuJoCoEngine", "MuJoCoWireEngine", "mujoco",
           "pip install .[mujoco]", package_version("mujoco"), MujocoSettings, check=check_mujoco, design_ms=3.0,
           native_ms=1.3),
    Engine("ode", "pipeline.sim.engine.ode_engine", "OdeEngine", None, "ode",
           "apt-get install python3-pyode (Debian), see README", lambda: debian_version("python3-pyode libode8"),
           OdeSettings, loader="load_ode", design_ms=4.4),
    Engine("drake", "pipeline.sim.engine.drake_engine", "DrakeEngine", None, "pydrake", "pip install .[drake]",
           package_version("drake"), DrakeSettings, check=check_drake, held_out=True,
           design_ms=32.0),
)}

EngineName = StrEnum("EngineName", [(name, name) for name in ENGINES], module=__name__)
