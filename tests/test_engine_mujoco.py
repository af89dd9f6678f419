"""The MuJoCo engine: its model, its wire (a spatial tendon) against the numpy wire, what only MuJoCo
rejects. What every engine must do (kinematics, contacts, stops, standing, energy, determinism):
tests/test_engines.py."""

from __future__ import annotations

import math
import random
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

from pipeline.config import ConfigError, TendonModel  # noqa: E402
from pipeline.model.design import design_points  # noqa: E402
from pipeline.model.robot import MM  # noqa: E402
from pipeline.model.tendon import Wire, torques  # noqa: E402
from pipeline.sim.engine import EngineUnavailable, torque_engine  # noqa: E402
from pipeline.sim.engine.mujoco_engine import MuJoCoEngine  # noqa: E402
from pipeline.sim.spec import run_spec  # noqa: E402
from tests.conftest import jump_config  # noqa: E402
from tests.test_engines import engine_fixture  # noqa: E402
from tests.test_jump import CLUSTERS  # noqa: E402

engine = engine_fixture("mujoco")


def test_torque_engine_builds_mujoco(engine):
    assert isinstance(engine, MuJoCoEngine)
    assert engine.model.opt.timestep == 0.001
    assert math.isclose(float(engine.model.body_mass.sum()), engine.robot.mass, rel_tol=1e-12)


def test_missing_mujoco_says_how_to_install(engine, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` raise ImportError
    with pytest.raises(EngineUnavailable, match=r"pip install \.\[mujoco\]"):
        torque_engine(engine.sim)


def test_restitution_is_rejected():
    cfg = jump_config("sim=mujoco", "sim.restitution=0.5")
    with pytest.raises(ConfigError, match="sim.restitution"):
        MuJoCoEngine(run_spec(cfg).physics)


@pytest.mark.parametrize("cluster", sorted(CLUSTERS))
def test_wire_generalised_force_matches_numpy(engine, cluster):
    """MuJoCo's spatial tendon through the four sites is the numpy wire: -T dL/dq at the crouch."""
    robot, tension = engine.robot, 10.0
    p1a, p2a = design_points(CLUSTERS[cluster])
    wire = Wire(robot, p1a, p2a)
    length, c1, c2, c3 = wire.state(robot.crouch)
    expected = torques(TendonModel.wire, tension, c1, c2, c3)
    force = engine.tendon_generalized_force(robot.crouch_pose(), p1a, p2a, tension)
    for got, want in zip(force[3:], expected, strict=True):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert np.abs(force[:3]).max() < 1e-12  # an internal force: no net force or moment on the robot
    assert engine.wire_state(robot.crouch_pose(), p1a, p2a)[0] == pytest.approx(length, rel=1e-12)


def test_wire_matches_numpy_away_from_the_crouch(engine):
    robot, rng = engine.robot, random.Random(5)
    p1a, p2a = design_points(CLUSTERS[3])
    wire = Wire(robot, p1a, p2a)
    for _ in range(20):
        theta = tuple(rng.uniform(lo, hi) for lo, hi in zip(robot.stop_lower, robot.stop_upper, strict=True))
        q = (rng.uniform(-1, 1), rng.uniform(0, 1), rng.uniform(-math.pi, math.pi), *theta)
        length, dldq = engine.wire_state(q, p1a, p2a)
        want_length, c1, c2, c3 = wire.state(theta)
        assert length == pytest.approx(want_length, rel=1e-12)
        np.testing.assert_allclose(-dldq[3:], (c1, c2, c3), rtol=1e-9, atol=1e-13)


def test_mm_design_points_are_si():
    p1a, _ = design_points(CLUSTERS[1])
    assert p1a == (25.7 * MM, -102.5 * MM)
