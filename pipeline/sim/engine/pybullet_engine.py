"""pybullet (Bullet Featherstone multibody) engine for the planar robot.

The maintainers' planar pattern (bullet3 `biped2d_pybullet.py`): a fixed world base, a prismatic x
and a prismatic z slider and a revolute pitch joint at the trunk's centre of mass, then hip, knee
and ankle. The sliders are massless in the model; Bullet needs a positive mass, so they get
`sim.slider_mass` (default 1 mg, 1e-5 of the robot). Distorting defaults are switched off here:
link damping (0.04 -> 0), the 100 rad/s joint velocity clamp (-> `sim.max_joint_velocity`), the
velocity motors on every joint (disabled with force 0), and the inertia that loadURDF would
otherwise recompute from the collision boxes (URDF_USE_INERTIA_FROM_FILE).
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import tempfile

from pipeline.model.robot import Link, Point, Robot
from pipeline.sim.engine import NO_CONTACT, Contacts, State
from pipeline.sim.spec import Physics


@contextlib.contextmanager
def _quiet():
    """pybullet prints its build banner from C (to stderr, once per process); keep our output readable."""
    saved = [os.dup(fd) for fd in (1, 2)]
    libc = ctypes.CDLL(None)
    try:
        with open(os.devnull, "w") as devnull:
            for fd in (1, 2):
                os.dup2(devnull.fileno(), fd)
            yield
    finally:
        libc.fflush(None)
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


with _quiet():
    import pybullet as pb

SLIDERS = 3  # slider x, slider z, pitch: pybullet joints 0..2; hip, knee, ankle are 3..5
BREAKING_FACTOR = 0.02  # Bullet's gContactBreakingThreshold: a manifold holds points within this x a shape's size


def listed_within(robot: Robot) -> float:
    """How near the ground [m] Bullet's contact manifolds list every link's points: BREAKING_FACTOR times a
    link's angular motion disc (the half diagonal of its boxes' bounds plus the bounds' centre's distance
    from its centre of mass), the smallest over the links. Without the 1 mm margin Bullet adds to a link of
    several boxes: a lower bound."""
    discs = []
    for link in robot.links:
        corners = [(cx + sign_x * sx / 2 - link.com[0], cy + sign_y * sy / 2 - link.com[1])
                   for (cx, cy), sx, sy in link.boxes for sign_x in (-1, 1) for sign_y in (-1, 1)]
        (x0, y0), (x1, y1) = map(min, zip(*corners, strict=True)), map(max, zip(*corners, strict=True))
        half = math.hypot((x1 - x0) / 2, link.depth / 2, (y1 - y0) / 2)
        discs.append(half + math.hypot((x0 + x1) / 2, (y0 + y1) / 2))
    return BREAKING_FACTOR * min(discs)


def _inertial(mass: float, inertia: float, xyz: tuple[float, float, float]) -> str:
    x, y, z = xyz
    return (
        f'<inertial><origin xyz="{x!r} {y!r} {z!r}"/><mass value="{mass!r}"/>'
        f'<inertia ixx="{inertia!r}" iyy="{inertia!r}" izz="{inertia!r}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _collisions(link: Link, origin: tuple[float, float], kinds: tuple[str, ...] = ("collision",)) -> str:
    parts = []
    for (cx, cy), sx, sy in link.boxes:
        parts.extend(
            f'<{kind}><origin xyz="{cx - origin[0]!r} 0 {cy - origin[1]!r}"/>'
            f'<geometry><box size="{sx!r} {link.depth!r} {sy!r}"/></geometry></{kind}>' for kind in kinds
        )
    return "".join(parts)


def robot_urdf(robot: Robot, slider_mass: float, frames: dict[str, tuple[int, Point]] | None = None) -> str:
    """URDF of the planar robot; the link frames of thigh, shank and foot sit at their proximal
    joints, the trunk's at its centre of mass, all axes aligned with Sigma0 (x, y -> x, z). `frames`
    (name: link index, point in Sigma0 at theta = 0) adds massless frames on fixed joints and a visual per
    box, for other tools (pybullet's URDF_MERGE_FIXED_LINKS would drop the links' centre-of-mass offsets:
    the engine finds its joints and links by name instead)."""
    tiny = slider_mass * 1e-4
    trunk = robot.links[0]
    frame_origins = [trunk.com, *robot.joints]
    parts = ['<?xml version="1.0"?><robot name="jumpwire"><link name="world"/>']
    for name in ("slider_x", "slider_z"):
        parts.append(f'<link name="{name}">{_inertial(slider_mass, tiny, (0.0, 0.0, 0.0))}</link>')
    for k, link in enumerate(robot.links):
        origin = frame_origins[k]
        com = (link.com[0] - origin[0], 0.0, link.com[1] - origin[1])
        kinds = ("collision",) if frames is None else ("visual", "collision")
        parts.append(f'<link name="{link.name}">{_inertial(link.mass, link.inertia, com)}'
                     f"{_collisions(link, origin, kinds)}</link>")
    parts.append('<joint name="slide_x" type="prismatic"><parent link="world"/><child link="slider_x"/>'
                 '<axis xyz="1 0 0"/><limit lower="-1000" upper="1000" effort="0" velocity="1000"/></joint>')
    parts.append('<joint name="slide_z" type="prismatic"><parent link="slider_x"/><child link="slider_z"/>'
                 '<axis xyz="0 0 1"/><limit lower="-1000" upper="1000" effort="0" velocity="1000"/></joint>')
    parts.append('<joint name="pitch" type="continuous"><parent link="slider_z"/><child link="trunk"/>'
                 '<axis xyz="0 -1 0"/></joint>')
    for i, name in enumerate(("hip", "knee", "ankle")):
        parent, child = robot.links[i], robot.links[i + 1]
        po, co = frame_origins[i], frame_origins[i + 1]
        lo, hi = robot.stop_lower[i], robot.stop_upper[i]
        parts.append(
            f'<joint name="{name}" type="revolute"><parent link="{parent.name}"/><child link="{child.name}"/>'
            f'<origin xyz="{co[0] - po[0]!r} 0 {co[1] - po[1]!r}"/><axis xyz="0 -1 0"/>'
            f'<limit lower="{lo!r}" upper="{hi!r}" effort="0" velocity="1000"/></joint>'
        )
    for name, (k, p) in (frames or {}).items():
        origin = frame_origins[k]
        parts.append(f'<link name="{name}">{_inertial(0.0, 0.0, (0.0, 0.0, 0.0))}</link>'
                     f'<joint name="{name}_fixed" type="fixed"><parent link="{robot.links[k].name}"/>'
                     f'<child link="{name}"/><origin xyz="{p[0] - origin[0]!r} 0 {p[1] - origin[1]!r}"/></joint>')
    parts.append("</robot>")
    return "".join(parts)


class PyBulletEngine:
    """One DIRECT client holding the ground and the robot; reused across designs via `reset`."""

    def __init__(self, sim: Physics, urdf: str | None = None):
        with _quiet():
            self.client = pb.connect(pb.DIRECT)
        self.robot = sim.robot
        self.sim = sim
        self._urdf = robot_urdf(sim.robot, sim.slider_mass) if urdf is None else urdf  # given: a kit's, read back
        # a tolerance beyond what the manifolds hold is measured with getClosestPoints (a query of its own)
        self._listed = listed_within(sim.robot)
        self._build()

    def _build(self) -> None:
        c = self.client
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -self.sim.gravity, physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.sim.dt,
            numSubSteps=0,
            numSolverIterations=self.sim.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        self.ground = pb.createMultiBody(0, plane, physicsClientId=c)
        pb.changeDynamics(self.ground, -1, lateralFriction=1.0, restitution=1.0, physicsClientId=c)
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
            f.write(self._urdf)
        try:
            self.body = pb.loadURDF(
                f.name, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c
            )
        finally:
            os.unlink(f.name)
        for j in range(pb.getNumJoints(self.body, physicsClientId=c)):
            pb.changeDynamics(
                self.body,
                j,
                linearDamping=0.0,
                angularDamping=0.0,
                jointDamping=0.0,
                restitution=self.sim.restitution,
                maxJointVelocity=self.sim.max_joint_velocity,
                physicsClientId=c,
            )
        self._mu = None  # pybullet drops lateralFriction from a changeDynamics call that also sets damping or
        self.set_friction(self.sim.friction)  # maxJointVelocity (the URDF default 0.5 stays): set it alone
        # joints and links by name: a URDF with extra frames (a build kit's) numbers them otherwise
        child = {pb.getJointInfo(self.body, j, physicsClientId=c)[12].decode(): j
                 for j in range(pb.getNumJoints(self.body, physicsClientId=c))}
        self.links = links = [child[link.name] for link in self.robot.links]  # pybullet's index of each link
        self.joints = [child[name] for name in ("slider_x", "slider_z", "trunk")] + links[1:]
        self._driven = self.joints[SLIDERS:]
        self._foot = links[3]
        self._fall = frozenset(links[k] for k, fall in enumerate(self.robot.fall) if fall)  # Robot.fall
        pb.setJointMotorControlArray(
            self.body, self.joints, pb.VELOCITY_CONTROL, forces=[0.0] * 6, physicsClientId=c
        )

    def reset(self, q: State) -> None:
        # Resetting the joints is not enough: a contact manifold that survives from the previous
        # design (same crouch, same contact points) warm-starts the solver with its old impulses.
        # Lifting the robot far off the ground and running the broadphase once frees that pair, so
        # a design's result does not depend on what this client simulated before
        # (tests/test_jump.py::test_history_does_not_leak), far cheaper than rebuilding the world.
        c = self.client
        pb.resetJointState(self.body, 1, q[1] + 100.0, 0.0, physicsClientId=c)
        pb.performCollisionDetection(physicsClientId=c)
        for j, value in enumerate(q):
            pb.resetJointState(self.body, j, value, 0.0, physicsClientId=c)

    def read(self) -> tuple[State, State]:
        states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return tuple([s[0] for s in states]), tuple([s[1] for s in states])

    def set_friction(self, mu: float) -> None:
        if mu != self._mu:  # a changeDynamics call of its own, as `_build` explains
            for j in range(pb.getNumJoints(self.body, physicsClientId=self.client)):
                pb.changeDynamics(self.body, j, lateralFriction=mu, physicsClientId=self.client)
            self._mu = mu

    def step(self, torques: tuple[float, float, float]) -> None:
        pb.setJointMotorControlArray(
            self.body, self.joints[SLIDERS:], pb.TORQUE_CONTROL, forces=torques, physicsClientId=self.client
        )
        pb.stepSimulation(physicsClientId=self.client)

    def advance(self, torques: tuple[float, float, float], tolerance: float) -> tuple:
        """`step`, `read` and `contacts` in one call, as the jump loop uses them every step:
        (q, qd, foot contact, body contact, depth)."""
        c, robot, ground = self.client, self.body, self.ground
        # beyond the manifolds: the points at the step's start, where the step finds its manifold's points
        near = pb.getClosestPoints(robot, ground, tolerance, physicsClientId=c) if tolerance > self._listed else None
        pb.setJointMotorControlArray(robot, self._driven, pb.TORQUE_CONTROL, forces=torques, physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        s0, s1, s2, s3, s4, s5 = pb.getJointStates(robot, self.joints, physicsClientId=c)
        q = (s0[0], s1[0], s2[0], s3[0], s4[0], s5[0])
        qd = (s0[1], s1[1], s2[1], s3[1], s4[1], s5[1])
        points = pb.getContactPoints(robot, ground, physicsClientId=c) if near is None else near
        if not points:  # in flight: the common case, keep it cheap
            return q, qd, False, False, 0.0
        found = self._classify(points, tolerance)
        return q, qd, found.foot, found.body, found.depth

    def contacts(self, tolerance: float) -> Contacts:
        if tolerance > self._listed:  # the points now (the manifolds' are those the last step found)
            points = pb.getClosestPoints(self.body, self.ground, tolerance, physicsClientId=self.client)
        else:
            points = pb.getContactPoints(self.body, self.ground, physicsClientId=self.client)
        return self._classify(points, tolerance) if points else NO_CONTACT

    def _classify(self, points: tuple, tolerance: float) -> Contacts:
        foot = body = False
        fall = self._fall
        depth = 0.0
        for point in points:
            distance = point[8]
            if distance <= tolerance:
                if -distance > depth:
                    depth = -distance
                if point[3] == self._foot:
                    foot = True
                elif point[3] in fall:
                    body = True
        return Contacts(foot, body, depth)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            pb.disconnect(physicsClientId=self.client)
