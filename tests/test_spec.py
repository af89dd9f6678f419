"""The run specification: built once from the config in SI, and varied per run without rebuilding
engines (friction, pulleys, tension) while giving exactly what a freshly configured run gives."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from pipeline.config import DesignConfig
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config, jump_spec
from tests.test_jump import CLUSTERS


def test_spec_is_si_and_immutable():
    cfg = jump_config("design=cluster3", "outcome.contact_distance=0.7", "actuator.stroke_limit=true")
    spec = run_spec(cfg)
    d = cfg.design
    assert spec.p1a == pytest.approx((d.x_h * 1e-3, d.y_h * 1e-3)) and spec.p2a == pytest.approx((d.x_k * 1e-3,
                                                                                                   d.y_k * 1e-3))
    assert spec.limits.contact_distance == pytest.approx(0.7e-3)
    assert spec.limits.height_threshold == pytest.approx(cfg.outcome.height_threshold * 1e-3)
    assert spec.stroke == pytest.approx(cfg.actuator.stroke * 1e-3)
    assert math.isinf(run_spec(jump_config()).stroke)
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.tension = 5.0  # type: ignore[misc]


@pytest.mark.parametrize("engine", ["pybullet", "mujoco", "ode"])
def test_per_run_settings_equal_a_fresh_configuration(engine):
    """One engine, runs with other friction, tension and pulleys in any order: each row equals the row of a
    Jumper configured with those values from the start (bit for bit)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    base = jump_config(f"sim={engine}")
    variants = [(0.6, 10.0, CLUSTERS[1]), (0.8, 9.5, CLUSTERS[2]), (1.0, 10.5, CLUSTERS[3]), (0.6, 10.0, CLUSTERS[4])]
    spec = run_spec(base)
    specs = [dataclasses.replace(spec.with_design(d), tension=t,
                                 physics=dataclasses.replace(spec.physics, friction=mu)) for mu, t, d in variants]
    shared = Jumper(run_spec(base))
    together = [json.dumps(o.as_row()) for o, _ in shared.run_specs(specs)]
    shared.close()
    for (mu, t, d), row in zip(variants, together, strict=True):
        alone = Jumper(jump_spec(f"sim={engine}", f"sim.friction={mu}", f"actuator.tension={t}"))
        assert json.dumps(alone.run(DesignConfig(d.x_h, d.y_h, d.x_k, d.y_k))[0].as_row()) == row
        alone.close()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco", "ode"])
def test_friction_reaches_the_engine(engine):
    """The configured friction is what the contacts use: a slippery ground changes the push-off."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    heights = {mu: Jumper(jump_spec(f"sim={engine}", f"sim.friction={mu}")).run(CLUSTERS[1])[0].height
               for mu in (0.05, 0.8)}
    assert heights[0.05] != heights[0.8]


def test_pybullet_links_carry_the_configured_friction():
    from pipeline.sim.engine.pybullet_engine import pb

    jumper = Jumper(jump_spec("sim=pybullet", "sim.friction=0.7"))
    engine = jumper.engine
    assert [pb.getDynamicsInfo(engine.body, j, physicsClientId=engine.client)[1] for j in range(6)] == [0.7] * 6
    jumper.close()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_moved_wire_ends_equal_a_configured_robot(engine):
    """P0a and P3a moved per run equal a robot configured with them (the wire alone uses them)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    base = jump_config(f"sim={engine}", "design=cluster2")
    mm = 1e-3  # the config boundary converts exactly this way
    moved = dataclasses.replace(run_spec(base), p0a=(-11.2 * mm, -78.3 * mm), p3a=(-14.6 * mm, -320.4 * mm))
    jumper = Jumper(run_spec(base))
    got = json.dumps(jumper.run_specs([moved])[0][0].as_row())
    jumper.close()
    alone = Jumper(jump_spec(f"sim={engine}", "design=cluster2", "robot.p0a=[-11.2,-78.3]",
                               "robot.p3a=[-14.6,-0.4]"))
    assert json.dumps(alone.run(DesignConfig(**vars(base.design)))[0].as_row()) == got
    alone.close()
