"""The ODE engine: its model and settings, the import fallback, the plane. What every engine must do
(kinematics, one step's dynamics, contacts, stops, standing, energy, determinism): tests/test_engines.py.
ODE's Python bindings are required (CI installs Debian's python3-pyode): not skipped."""

from __future__ import annotations

import math
import sys

import pytest

from pipeline.sim.engine import EngineUnavailable, torque_engine
from pipeline.sim.engine.ode_engine import MISSING_ODE, OdeEngine
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_engines import engine_fixture
from tests.test_jump import CLUSTERS

engine = engine_fixture("ode")


def test_torque_engine_builds_ode(engine):
    assert isinstance(engine, OdeEngine)
    assert engine.world.getGravity() == (0.0, -9.81, 0.0)
    masses = [body.getMass().mass for body in engine.bodies]
    assert math.isclose(sum(masses), engine.robot.mass, rel_tol=1e-12)


def test_missing_ode_says_how_to_install(engine, monkeypatch):
    monkeypatch.setitem(sys.modules, "ode", None)  # makes `import ode` raise ImportError, also on the retry
    with pytest.raises(EngineUnavailable) as err:
        torque_engine(engine.sim)
    assert str(err.value) == MISSING_ODE and "apt-get install python3-pyode" in MISSING_ODE


def test_stays_in_the_plane():
    """Every body keeps z = 0 and turns about z only through a whole jump (Plane2D + hinges)."""
    jumper = Jumper(jump_spec("sim=ode"))
    try:
        jumper.run(CLUSTERS[3])
        for body in jumper.engine.bodies:
            _, qx, qy, _ = body.getQuaternion()
            assert abs(body.getPosition()[2]) < 1e-9 and max(abs(qx), abs(qy)) < 1e-9
    finally:
        jumper.close()
