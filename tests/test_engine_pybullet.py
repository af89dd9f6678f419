"""The pybullet engine's contacts: Bullet's manifolds hold a link's points only within 2 % of its size of the
ground, so a larger `outcome.contact_distance` is measured with getClosestPoints, at the instant the
manifolds are of. What every engine must do: tests/test_engines.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.model.robot import build_robot
from pipeline.sim.engine import torque_engine
from pipeline.sim.engine.pybullet_engine import listed_within, pb
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config
from tests.test_engines import engine_fixture
from tests.test_jump import CLUSTERS

engine = engine_fixture("pybullet")


def _listed_by_bullet(engine, link: int) -> float:
    """The largest clearance [m] at which getContactPoints still lists a point of `link` (bisection)."""
    q0 = engine.robot.crouch_pose()
    c = engine.client
    engine.reset((q0[0], q0[1] + 0.5, *q0[2:]))
    above = min(p[8] for p in pb.getClosestPoints(engine.body, engine.ground, 1.0, linkIndexA=link,
                                                   physicsClientId=c))
    listed, missed = 0.0, 0.01
    for _ in range(30):
        mid = (listed + missed) / 2
        engine.reset((q0[0], q0[1] + 0.5 - above + mid, *q0[2:]))
        pb.performCollisionDetection(physicsClientId=c)
        if pb.getContactPoints(engine.body, engine.ground, linkIndexA=link, physicsClientId=c):
            listed = mid
        else:
            missed = mid
    return listed


@pytest.mark.parametrize("overrides", [(), ("robot.foot.width=40",), ("robot.foot.width=100",)])
def test_the_manifolds_list_points_as_far_as_listed_within_says(overrides):
    """The bound is Bullet's (0.65 mm for the paper's 60 mm foot, 0.47 mm for a 40 mm one: below the default
    0.5 mm), never above what Bullet lists, and the smallest link's exactly (the trunk's 1 mm margin aside)."""
    cfg = jump_config("sim=pybullet", *overrides)
    eng = torque_engine(run_spec(cfg).physics)
    try:
        listed = [_listed_by_bullet(eng, link) for link in eng.links]
    finally:
        eng.close()
    bound = listed_within(build_robot(cfg.robot))
    assert bound <= min(listed) + 1e-9
    assert bound == pytest.approx(min(listed), abs=1e-8)


def test_both_ways_of_reading_contacts_give_the_same_jumps_where_both_hold():
    """At 0.6 mm (within the manifolds) the jumps read through getClosestPoints equal those read from the
    manifolds, every outcome field exactly: the same points at the same instant."""
    spec = run_spec(jump_config("sim=pybullet", "outcome.contact_distance=0.6"))
    closest = torque_engine(spec.physics)
    closest._listed = 0.0  # every tolerance beyond the manifolds
    manifolds, queried = Jumper(spec), Jumper(spec, engine=closest)
    try:
        for design in CLUSTERS.values():
            assert queried.run(design)[0].as_row() == manifolds.run(design)[0].as_row()
    finally:
        manifolds.close()
        queried.close()


@pytest.mark.parametrize("tolerance", [0.5, 0.9, 3.0])
def test_lift_off_comes_at_the_contact_distance(tolerance):
    """The foot counts as on the ground exactly while its lowest corner is within the contact distance (of the
    state a step starts from, where Bullet's manifolds are found), also beyond the manifolds' 0.65 mm."""
    jumper = Jumper(run_spec(jump_config("sim=pybullet", f"outcome.contact_distance={tolerance}")))
    try:
        _, traj = jumper.run(CLUSTERS[1], record=True)
    finally:
        jumper.close()
    robot = jumper.robot
    foot, _ = robot.clearances(robot.place(np.asarray(traj.q)))
    contact = np.asarray(traj.foot_contact)
    off = int(np.argmin(contact))  # the first step without the foot on the ground
    assert off > 0 and contact[:off].all()
    assert foot[off - 1] <= tolerance * 1e-3 < foot[off]


def test_a_body_contact_beyond_the_manifolds(engine):
    """Upside down, the trunk's tip 2 mm above the ground (its manifold lists 1.4 mm): a body contact at 3 mm."""
    robot = engine.robot
    q = (0.0, 0.0, math.pi, 0.0, 0.0, 0.0)
    tip = min(robot.world_point(q, 0, (dx, 0.0))[1] for dx in (-0.005, 0.005))
    engine.reset((0.0, -tip + 0.002, math.pi, 0.0, 0.0, 0.0))
    assert engine.contacts(0.0015) == (False, False, 0.0)
    c = engine.contacts(0.003)
    assert (c.foot, c.body, c.depth) == (False, True, 0.0)
