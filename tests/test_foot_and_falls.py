"""The foot geometry (robot.foot_behind_ankle, robot.foot_side) and the fall rule (outcome.fall_links) as
config keys: every engine, the numpy model and the rules see the same foot box and split contacts into
foot / fall / neither alike; the defaults are the geometry every earlier run used (tests/test_reference.py
holds the outcomes bit for bit)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.config import ConfigError, DesignConfig, validate
from pipeline.model.robot import MM, build_robot
from pipeline.sim.engine import torque_engine
from pipeline.sim.jumper import simulate
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config
from tests.test_engines import ENGINES, _contacts

MOVED_FOOT = ("robot.foot_side=-0.5", "robot.foot_behind_ankle=10")  # heel 3.75 mm forward, 10 mm back
NO_SHANK = "outcome.fall_links=[trunk,actuator,thigh]"
DEPTH = 0.0002  # [m] how far the lowest point is pushed into the ground


@pytest.fixture(params=ENGINES)
def name(request):
    if request.param == "mujoco":
        pytest.importorskip("mujoco")
    return request.param


def _engine(name: str, *overrides: str):
    return torque_engine(run_spec(jump_config(f"sim={name}", *overrides)).physics)


def test_default_foot_is_the_old_geometry_exactly(robot):
    """Heel, toe and the foot box are the floats of the formulas before these keys existed."""
    l1, l2, l3, l4 = robot.lengths
    t = 15.0 * MM
    ankle = (0.0, -l1 - l2 - l3)
    assert robot.heel == (ankle[0] - t, ankle[1]) and robot.toe == (ankle[0] - t, ankle[1] - l4)
    assert robot.links[3].boxes == (((ankle[0] - t / 2, ankle[1] - l4 / 2), t, l4),)
    assert robot.fall == (True, True, True, False)


def test_foot_keys_move_box_heel_and_toe_together(cfg):
    """foot_side moves the thickness across the ankle line (+1: in front, heel and toe on the axis),
    foot_behind_ankle slides the box back; heel and toe stay the corners of the box's ground-side (-X) face."""
    for side, behind in ((-0.5, 10.0), (1.0, 10.0), (0.0, 5.0)):
        moved = build_robot(jump_config(f"robot.foot_side={side}", f"robot.foot_behind_ankle={behind}").robot)
        ankle = moved.joints[2]
        (cx, cy), sx, sy = moved.links[3].boxes[0]
        sole = ankle[0] - (1 - side) * 0.0075
        assert moved.heel == pytest.approx((sole, ankle[1] + behind * MM), abs=1e-15)
        assert moved.toe == pytest.approx((sole, ankle[1] + behind * MM - 0.060), abs=1e-15)
        assert (cx - sx / 2, cy + sy / 2) == pytest.approx(moved.heel, abs=1e-15)
        assert (cx - sx / 2, cy - sy / 2) == pytest.approx(moved.toe, abs=1e-15)
        assert moved.links[3].com == (cx, cy) and moved.p3a == build_robot(cfg.robot).p3a  # P3a is its own key
    for bad in ("robot.foot_side=1.5", "robot.foot_behind_ankle=-1", "robot.foot_behind_ankle=60"):
        with pytest.raises(ConfigError):
            validate(jump_config(bad))


def test_a_crouch_with_the_shank_in_the_ground_is_refused():
    """With the thickness in front of the ankle line the flat foot drops the ankle onto the ground and the
    shank's 20 mm box into it (7.66 mm at +1): no design could start; the default leaves it 7.34 mm up."""
    assert build_robot(jump_config().robot).crouch_problem() is None
    assert build_robot(jump_config("robot.foot_side=-0.5").robot).crouch_problem() is None
    problem = build_robot(jump_config("robot.foot_side=1").robot).crouch_problem()
    assert problem is not None and "shank's box lies 7.66 mm" in problem


@pytest.mark.parametrize(("corner", "tilt"), [("heel", 0.1), ("toe", -0.1)])
def test_engines_touch_the_ground_at_the_models_heel_and_toe(name, corner, tilt):
    """Crouched with the foot turned so that heel (toe) is the lowest point, pushed DEPTH into the ground by the
    numpy model's heel (toe): each engine's own collision finds a foot contact exactly DEPTH deep, so its
    foot box has that corner where `Robot` has it, for a moved foot as for the default one. The moved
    heel lies 10 mm from the default one, far beyond the 1e-9 agreement asked here."""
    for overrides in ((), MOVED_FOOT):
        engine = _engine(name, *overrides)
        try:
            robot = engine.robot
            q = list(robot.crouch_pose())
            q[5] += tilt  # the foot turned about the ankle, toe up (heel lowest) or down
            point = robot.world_point(tuple(q), 3, getattr(robot, corner))
            q[1] -= point[1] + DEPTH
            lows = robot.ground_clearances(robot.place(np.array([q])))
            assert lows.foot[0] == pytest.approx(-DEPTH, abs=1e-12)  # the corner is the lowest point
            assert lows.fall[0] > 0.001  # nothing else within the 0.5 mm tolerance
            engine.reset(tuple(q))
            c = _contacts(engine, name, 0.0005)
            assert (c.foot, c.body) == (True, False)
            assert c.depth == pytest.approx(DEPTH, abs=1e-9)
        finally:
            engine.close()


def _shank_pose(robot) -> tuple[float, ...]:
    """A state whose lowest point is on the shank, every other link at least 5 mm higher, DEPTH deep."""
    rng = np.random.default_rng(7)
    for _ in range(10_000):
        q = np.array([0.0, 0.0, *rng.uniform(-math.pi, math.pi, 1), *rng.uniform(-1.5, 1.5, 3)])
        z = robot.corners(robot.place(q[None]))[0].imag[0]
        links = robot._corner_link
        low = [z[links == k].min() for k in range(4)]
        if low[2] < min(low[k] for k in (0, 1, 3)) - 0.005:
            q[1] -= low[2] + DEPTH
            return tuple(q)
    raise AssertionError("no shank-down state found")


def test_fall_links_decide_which_contacts_are_a_fall(name):
    """The same shank-down state is a fall by default and neither foot nor fall without the shank in
    outcome.fall_links, in the engine's contacts and in the numpy model's clearances alike; the depth is
    reported either way (a blow-up deep in the ground is one whatever touches)."""
    pose = None
    for overrides, fall in (((), True), ((NO_SHANK,), False)):
        engine = _engine(name, *overrides)
        try:
            robot = engine.robot
            pose = pose or _shank_pose(robot)
            engine.reset(pose)
            c = _contacts(engine, name, 0.0005)
            assert (c.foot, c.body) == (False, fall)
            assert c.depth == pytest.approx(DEPTH, abs=1e-9)
            lows = robot.ground_clearances(robot.place(np.array([pose])))
            assert (lows.fall[0] <= 0.0005) == fall and lows.foot[0] > 0.0005
            assert lows.lowest[0] == pytest.approx(-DEPTH, abs=1e-12)
        finally:
            engine.close()
    none = build_robot(jump_config().robot, [])
    assert np.isinf(none.clearances(none.place(np.array([pose])))[1]).all()


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_a_fall_onto_the_knee_counts_later_without_thigh_and_shank(engine):
    """A design (found on the smoke grid) that falls onto its knee, the trunk 30 mm up: by default it
    falls there; with only trunk and actuator counting it goes on until the trunk touches, later. MuJoCo
    decides contacts by `Robot.clearances` (native wire), pybullet by its own contact points."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    design = DesignConfig(30.0, -95.0, 0.0, -208.75)
    ends = {}
    for fall_links in ("[trunk,actuator,thigh,shank]", "[trunk,actuator]"):
        cfg = jump_config(f"sim={engine}", f"outcome.fall_links={fall_links}")
        outcome, trajectory = simulate(run_spec(cfg, design), record=True)
        robot = run_spec(cfg).robot
        place = robot.place(np.array([trajectory.q_end]))
        trunk = robot.corners(place)[0].imag[0][robot._corner_link == 0].min()
        assert outcome.category == "fell"
        assert robot.clearances(place)[1][0] <= cfg.outcome.contact_distance * MM  # a fall link is down
        ends[fall_links] = (outcome.t_end, trunk)
    (t_default, trunk_default), (t_trunk, trunk_trunk) = ends.values()
    assert trunk_default > 0.01 and trunk_trunk <= 0.0005  # knee down first, the trunk only later
    assert t_trunk > t_default


def test_fall_links_must_name_known_parts_trunk_and_actuator_together():
    for bad in ("outcome.fall_links=[trunk]", "outcome.fall_links=[foot]", "outcome.fall_links=[shank,shank]"):
        with pytest.raises(ConfigError):
            validate(jump_config(bad))
    validate(jump_config("outcome.fall_links=[]"))
