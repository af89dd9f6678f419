"""Drake (Toyota Research Institute's `pydrake`) for the planar robot: a discrete `MultibodyPlant`.

A `PlanarJoint` on a world frame turned so its x-y plane is our x-z plane (its z axis along -y) carries the
trunk at its centre of mass: its (x, y, theta) are exactly (x, z, psi). Hip, knee and ankle are revolute
joints about (0, -1, 0) with the robot's stops as Drake's joint limits, each with an actuator the Python
loop's torques drive. Bodies sit at their centres of mass with the masses and inertias of `Robot`. With
`sim.drake.contact=point` each box collides through its four in-plane corners (zero-radius spheres: a
box's contact with the ground is at its corners, and Drake's point contact gives one point per geometry
pair); with `hydroelastic` the boxes are compliant hydroelastic boxes on a rigid half space. A step is the
plant's own discrete update (`ExecuteForcedEvents`), without a `Simulator` (docs/engines.md).
"""

from __future__ import annotations

import contextlib
import logging
import math
from collections.abc import Iterator

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    HalfSpace,
    ProximityProperties,
    RoleAssign,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    CoulombFriction,
    DiscreteContactApproximation,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PlanarJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)
from pydrake.systems.framework import DiagramBuilder

from pipeline.model.robot import box_corners
from pipeline.sim.engine import Contacts, State
from pipeline.sim.spec import Physics

SOLVERS = {"sap": DiscreteContactApproximation.kSap, "tamsi": DiscreteContactApproximation.kTamsi,
           "lagged": DiscreteContactApproximation.kLagged, "similar": DiscreteContactApproximation.kSimilar}
AXIS = [0.0, -1.0, 0.0]  # counter-clockwise in the (x, z) plane, as theta counts
PLANE = RotationMatrix.MakeXRotation(math.pi / 2)  # x -> x, y -> z, z -> -y: the planar joint's frame


@contextlib.contextmanager
def _quiet_drake() -> Iterator[None]:
    """Drake warns, on registering a rigid half space, that deformable bodies will not touch it: this model
    has none."""
    log = logging.getLogger("drake")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)


class DrakeEngine:
    """One diagram (plant and scene graph) and one context holding the ground and the robot; reused across
    designs via `reset`."""

    def __init__(self, sim: Physics):
        self.robot = robot = sim.robot
        self.sim = sim
        self.dt = float(sim.dt)
        cfg = sim.settings
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=self.dt)
        self.plant, self.scene_graph = plant, scene_graph
        plant.set_discrete_contact_approximation(SOLVERS[cfg.solver])
        plant.set_contact_model(ContactModel.kPoint if cfg.contact == "point" else ContactModel.kHydroelastic)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -float(sim.gravity)])
        self.bodies = []
        for link in robot.links:
            i = float(link.inertia)
            inertia = SpatialInertia.MakeFromCentralInertia(float(link.mass), [0.0, 0.0, 0.0],
                                                            RotationalInertia(i, i, i))
            self.bodies.append(plant.AddRigidBody(link.name, inertia))
        trunk_frame = plant.AddFrame(FixedOffsetFrame("trunk_plane", self.bodies[0].body_frame(),
                                                      RigidTransform(PLANE, [0.0, 0.0, 0.0])))
        world_frame = plant.AddFrame(FixedOffsetFrame("world_plane", plant.world_frame(),
                                                      RigidTransform(PLANE, [0.0, 0.0, 0.0])))
        self.planar = plant.AddJoint(PlanarJoint("planar", world_frame, trunk_frame, [0.0, 0.0, 0.0]))
        self.joints = []
        for i, name in enumerate(("hip", "knee", "ankle")):
            parent, child = robot.links[i], robot.links[i + 1]
            jx, jy = robot.joints[i]
            on_parent = plant.AddFrame(FixedOffsetFrame(f"{name}_parent", self.bodies[i].body_frame(),
                                                        RigidTransform(_offset((jx, jy), parent.com))))
            on_child = plant.AddFrame(FixedOffsetFrame(f"{name}_child", self.bodies[i + 1].body_frame(),
                                                       RigidTransform(_offset((jx, jy), child.com))))
            joint = plant.AddJoint(RevoluteJoint(name, on_parent, on_child, AXIS, float(robot.stop_lower[i]),
                                                 float(robot.stop_upper[i]), 0.0))
            plant.AddJointActuator(name, joint)
            self.joints.append(joint)
        self._mu = float(sim.friction)
        self._geometries: list[tuple[object, ProximityProperties]] = []  # (id, properties) of every collider
        self._corners: list[tuple[int, float, float]] = []  # (link, x, z in the body frame) of every box corner
        with _quiet_drake():
            self._register_collisions(plant, cfg)
            plant.Finalize()
            self.diagram = builder.Build()
            self.context = self.diagram.CreateDefaultContext()
        self._plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self._geometry_context = scene_graph.GetMyMutableContextFromRoot(self.context)
        self._actuation = plant.get_actuation_input_port().FixValue(self._plant_context, np.zeros(3))
        self._torques = np.zeros(3)
        # per joint: (joint - parent's CoM, child's CoM - joint) in Sigma0 at theta = 0
        self._chain = [((jx - parent.com[0], jy - parent.com[1]), (child.com[0] - jx, child.com[1] - jy))
                       for (jx, jy), parent, child in zip(robot.joints, robot.links, robot.links[1:], strict=False)]
        order = [self.planar.position_start(), *(j.position_start() for j in self.joints)]
        assert order == [0, 3, 4, 5], order  # q and qd read straight off the plant's vectors
        self._link_corners = [[(x, z) for k, x, z in self._corners if k == link] for link in range(4)]
        self._low = (math.inf, math.inf, math.inf)  # lowest corner of the foot, of the fall links, of all [m]
        self.reset(robot.crouch_pose())

    def _register_collisions(self, plant: object, cfg: object) -> None:
        friction = CoulombFriction(self._mu, self._mu)
        for k, (link, body) in enumerate(zip(self.robot.links, self.bodies, strict=True)):
            for n, (centre, sx, sy) in enumerate(link.boxes):
                corners = [_offset(c, link.com) for c in box_corners(centre, sx, sy)]
                self._corners += [(k, x, z) for x, _, z in corners]
                if cfg.contact == "point":
                    for m, corner in enumerate(corners):
                        props = self._properties(cfg, friction, rigid=False)
                        gid = plant.RegisterCollisionGeometry(body, RigidTransform(corner), Sphere(0.0),
                                                              f"{link.name}_{n}_{m}", props)
                        self._geometries.append((gid, props))
                else:
                    props = self._properties(cfg, friction, rigid=False)
                    gid = plant.RegisterCollisionGeometry(body, RigidTransform(_offset(centre, link.com)),
                                                          Box(sx, link.depth, sy), f"{link.name}_{n}", props)
                    self._geometries.append((gid, props))
        props = self._properties(cfg, friction, rigid=True)
        gid = plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", props)
        self._geometries.append((gid, props))

    @staticmethod
    def _properties(cfg: object, friction: CoulombFriction, rigid: bool) -> ProximityProperties:
        """A collider's contact properties. Drake combines the two sides' point stiffnesses in series and their
        dissipations weighted by stiffness: both sides get 2 x stiffness and the same dissipation, which
        combine to the configured values; the relaxation time is the robot's (the ground's is 0); equal
        friction combines to itself. With hydroelastic contact the ground is rigid, the boxes compliant."""
        props = ProximityProperties()
        AddContactMaterial(dissipation=float(cfg.dissipation), point_stiffness=2.0 * float(cfg.stiffness),
                           friction=friction, properties=props)
        props.AddProperty("material", "relaxation_time", 0.0 if rigid else float(cfg.relaxation_time))
        if cfg.contact == "hydroelastic":
            if rigid:
                AddRigidHydroelasticProperties(props)
            else:
                AddCompliantHydroelasticProperties(float(cfg.resolution), float(cfg.hydroelastic_modulus), props)
        return props

    # ----- Engine protocol -------------------------------------------------------------------
    def reset(self, q: State) -> None:
        """The plant's default state (no history: the discrete update depends on the state alone), then q at
        rest."""
        pc = self._plant_context
        self.plant.SetDefaultState(pc, pc.get_mutable_state())
        self.plant.SetPositions(pc, np.array(q, dtype=float))
        self._measure([float(v) for v in q])

    def read(self) -> tuple[State, State]:
        x = self.plant.GetPositionsAndVelocities(self._plant_context).tolist()
        return tuple(x[:6]), tuple(x[6:])

    def set_friction(self, mu: float) -> None:
        mu = float(mu)
        if mu == self._mu:
            return
        self._mu = mu
        friction = CoulombFriction(mu, mu)
        source = self.plant.get_source_id()
        for gid, props in self._geometries:
            props.UpdateProperty("material", "coulomb_friction", friction)
            self.scene_graph.AssignRole(self._geometry_context, source, gid, props, RoleAssign.kReplace)

    def step(self, torques: tuple[float, float, float]) -> None:
        self._update(torques)
        self._measure(self.plant.GetPositions(self._plant_context).tolist())

    def contacts(self, tolerance: float) -> Contacts:
        foot, fall, lowest = self._low
        return Contacts(foot <= tolerance, fall <= tolerance, max(0.0, -lowest) if lowest <= tolerance else 0.0)

    def advance(self, torques: tuple[float, float, float], tolerance: float) -> tuple:
        """`step`, `read` and `contacts` in one call, as the jump loop uses them every step."""
        self._update(torques)
        x = self.plant.GetPositionsAndVelocities(self._plant_context).tolist()
        self._measure(x)
        foot, fall, lowest = self._low
        return (tuple(x[:6]), tuple(x[6:]), foot <= tolerance, fall <= tolerance,
                max(0.0, -lowest) if lowest <= tolerance else 0.0)

    def close(self) -> None:
        pass

    # ----- internals ----------------------------------------------------------------------------
    def _update(self, torques: tuple[float, float, float]) -> None:
        """One discrete update of the plant with these joint torques."""
        t = self._torques
        t[0], t[1], t[2] = torques
        self._actuation.GetMutableData().set_value(t)
        self.diagram.ExecuteForcedEvents(self.context, False)

    def _measure(self, q: list[float]) -> None:
        """The lowest box corner above the ground of the foot, of the links whose contact is a fall, and of
        all, at Drake's state q (a box's lowest point is a corner: its exact distance to the ground). A body
        point (X, Y) of a link turned by a sits sin(a) X + cos(a) Y above the link's centre of mass: Drake's
        own poses (tests/test_engines.py holds its CoMs to the robot's to 1e-12 m), without a call per body."""
        angle = q[2]
        s, c = math.sin(angle), math.cos(angle)
        height = q[1]
        lows = []
        for k, corners in enumerate(self._link_corners):
            if k:
                (dx, dy), (ex, ey) = self._chain[k - 1]
                joint = height + s * dx + c * dy
                angle += q[2 + k]
                s, c = math.sin(angle), math.cos(angle)
                height = joint + s * ex + c * ey
            lows.append(min([height + s * x + c * z for x, z in corners]))
        fall = min([low for k, low in enumerate(lows[:3]) if self.robot.fall[k]], default=math.inf)  # foot: not a fall
        self._low = (lows[3], fall, min(lows))

    # ----- checks -------------------------------------------------------------------------------
    def set_state(self, q: State, qd: State) -> None:
        """Place the robot at q moving with qd (Drake's generalised velocities are qd)."""
        self.reset(q)
        self.plant.SetVelocities(self._plant_context, np.array(qd, dtype=float))

    def link_coms(self) -> list[tuple[float, float]]:
        """World (x, z) of every body's centre of mass (its frame's origin) now."""
        return [tuple(body.EvalPoseInWorld(self._plant_context).translation()[[0, 2]]) for body in self.bodies]

    def kinetic_energy(self) -> float:
        """Drake's kinetic energy of the plant [J], with its own masses and inertias."""
        return float(self.plant.CalcKineticEnergy(self._plant_context))


def _offset(point: tuple[float, float], origin: tuple[float, float]) -> list[float]:
    """A Sigma0 point (theta = 0) in the frame of a body whose origin is `origin` ((X, Y) -> (x, 0, z))."""
    return [point[0] - origin[0], 0.0, point[1] - origin[1]]
