"""The Drake engine: its model and settings, the lazy import, the missing library. What every engine must do
(kinematics, one step's dynamics, contacts, stops, standing, energy, determinism): tests/test_engines.py.
Drake is in the lock (`pip install .[drake]`); skipped only where it is missing."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import ConfigError, OptimizeConfig, validate
from pipeline.sim.engine import EngineUnavailable, torque_engine
from pipeline.sim.jumper import simulate
from tests.conftest import jump_config, jump_spec
from tests.test_engines import engine_fixture
from tests.test_jump import CLUSTERS

pytest.importorskip("pydrake")

from pipeline.sim.engine.drake_engine import DrakeEngine  # noqa: E402

engine = engine_fixture("drake")


def test_torque_engine_builds_drake(engine):
    assert isinstance(engine, DrakeEngine)
    plant = engine.plant
    assert plant.num_positions() == 6 and plant.num_velocities() == 6 and plant.num_actuators() == 3
    assert math.isclose(sum(body.default_mass() for body in engine.bodies), engine.robot.mass, rel_tol=1e-12)
    assert plant.time_step() == engine.dt == 0.001
    limits = [(j.position_lower_limits()[0], j.position_upper_limits()[0]) for j in engine.joints]
    assert limits == list(zip(engine.robot.stop_lower, engine.robot.stop_upper, strict=True))


def test_missing_drake_says_how_to_install(engine, monkeypatch):
    monkeypatch.setitem(sys.modules, "pydrake", None)  # makes `import pydrake` raise ImportError
    with pytest.raises(EngineUnavailable, match=r"^sim.engine=drake: cannot import pydrake .*pip install \.\[drake\]$"):
        torque_engine(engine.sim)


def test_drake_is_imported_only_when_asked_for():
    """A jump in another engine never imports pydrake (a second or so, and 170 MB, for nothing)."""
    code = ("import sys; from tests.conftest import jump_spec; from pipeline.sim.jumper import simulate; "
            "simulate(jump_spec('sim=pybullet')); print('pydrake' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "False"


def test_restitution_is_rejected():
    with pytest.raises(ConfigError, match="sim.restitution"):
        validate(jump_config("sim=drake", "sim.restitution=0.5"))


def test_friction_is_set_per_run(engine):
    """The crouch sliding forward at 1 m/s on its foot: friction, the only horizontal force, brakes the
    centre of mass by up to mu N (N about m g; the robot tips, so the trunk alone would not show it);
    friction is changed on the same engine between runs (as an ensemble does), and going back gives the
    first run's numbers."""
    crouch = engine.robot.crouch_pose()

    def braking(mu):
        engine.set_friction(mu)
        engine.set_state(crouch, (1.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        for _ in range(10):
            engine.step((0.0, 0.0, 0.0))
        return 1.0 - engine.plant.CalcCenterOfMassTranslationalVelocityInWorld(engine._plant_context)[0]

    high, low, again = braking(0.8), braking(0.05), braking(0.8)
    assert high == again
    assert 0.5 < low / (0.05 * 9.81 * 0.01) < 1.1  # [m/s] over 10 ms; 0.73 measured
    assert high > 10 * low


def test_the_plant_step_is_the_simulators():
    """A step is the plant's own discrete update, the one `Simulator.AdvanceTo` runs: the same states."""
    from pydrake.systems.analysis import Simulator

    spec = jump_spec("sim=drake").with_design(CLUSTERS[2])
    ours = DrakeEngine(spec.physics)
    theirs = DrakeEngine(spec.physics)
    simulator = Simulator(theirs.diagram, theirs.context)
    simulator.Initialize()
    for k in range(60):  # through lift-off of a push with the crouch's PD and a wire-like hip torque
        torques = (0.3 if k < 40 else 0.0, -0.1, 0.05)
        ours.step(torques)
        theirs._actuation.GetMutableData().set_value(list(torques))
        simulator.AdvanceTo((k + 1) * spec.dt)
        assert ours.read() == theirs.read()


def test_drake_is_held_out_from_the_search():
    """No search runs in Drake; by default a search's winner is checked there."""
    cfg = OmegaConf.to_object(compose_config("optimize", ["sim=drake"]))
    with pytest.raises(ConfigError, match=r"^sim.engine=drake: is held out"):
        validate(cfg)
    assert "drake" in [str(e) for e in OptimizeConfig().verify]


@pytest.mark.slow
def test_drake_agrees_with_ode_on_the_cluster_means_at_a_small_step():
    """At 0.25 ms the held-out engine and the paper's engine give the cluster means the same categories and
    heights within 5 mm (measured: 2.0, 3.3, 3.2, 9.9 mm; cluster 4's height is that of a fall)."""
    for cluster in sorted(CLUSTERS):
        drake, _ = simulate(jump_spec("sim=drake", "sim.dt=0.00025").with_design(CLUSTERS[cluster]))
        ode, _ = simulate(jump_spec("sim=ode", "sim.dt=0.00025").with_design(CLUSTERS[cluster]))
        assert drake.category == ode.category
        if drake.category != "fell":
            assert abs(drake.height - ode.height) < 5.0  # [mm]


def test_installed_like_the_rest():
    """The registry's install line names pyproject's extra, and the lock pins it (make test installs it)."""
    import tomllib
    from pathlib import Path

    from pipeline.config import ENGINES

    root = Path(__file__).resolve().parents[1]
    extras = tomllib.loads((root / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert ENGINES["drake"].install == "pip install .[drake]" and any(d.startswith("drake") for d in extras["drake"])
    assert re.search(r"^drake==\d", (root / "requirements.lock").read_text(), re.MULTILINE)
