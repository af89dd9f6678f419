"""ODE (the Open Dynamics Engine, the paper's engine) for the planar robot, through PyODE.

Axes: ODE's Plane2D joint keeps a body in ODE's x-y plane, turning about z only, so ODE's x-y plane is
our sagittal x-z plane: world x = ODE x, world z (up) = ODE y, gravity along -y, and a counter-clockwise
turn about ODE's +z is a counter-clockwise turn in our x-z plane (psi, theta > 0). Sigma0's (X, Y) map to
a body's local (x, y); the boxes' depth lies along ODE's z.

Bodies: trunk (+ actuator, one rigid body), thigh, shank, foot, each with its origin at its centre of
mass (ODE requires it), mass and in-plane inertia from `Robot` (isotropic, as in the other engines;
nothing is recomputed from the boxes). The boxes are geoms with offsets on their bodies.

Joints: a Plane2D joint on the trunk (it zeroes the out-of-plane velocities; ODE's ERP corrects its
z drift but nothing corrects the out-of-plane rotation, "left to the application" in ODE's plane2d.cpp:
with no out-of-plane force here that drift is round-off, ~1e-18 after 2 s, tests/test_engine_ode.py);
hip, knee and ankle hinges built at theta = 0 (ODE's zero angle is the pose at `setAxis`), attached
(parent, child) with axis (0, 0, -1): ODE measures body1 relative to body2, so with the axis reversed its
angle, rate and `addTorque` are exactly theta, theta' and the joint torque on the child (+) and the
parent (-). Stops: ParamLoStop/ParamHiStop = robot.stop_lower/stop_upper moved inside by sim.ode.stop_margin
(1e-6 rad: ODE enforces a stop only from the step the angle reaches it, and in the crouch, on three stops,
round-off leaves the angles 1e-14 inside), stiffness sim.ode.stop_erp/cfm. Like contacts, a stop is caught
only once passed: a joint hitting it at w rad/s overshoots by up to w dt for a step (2 deg at 1 ms, 47 rad/s).

Contacts: the ground is an ODE plane; only robot-ground pairs collide (as in the other engines), so
rather than a space and a Python near-callback, `step` calls `ode.collide(box, ground)` for each box whose
bounding box reaches the ground, and makes a contact joint (group emptied after every step) per point:
Coulomb friction mu = sim.friction on a pyramid (ContactApprox1) along x only (mu2 = 0: ODE's second
friction direction is z, out of the plane, held by the Plane2D joint anyway), softness sim.ode.contact_erp
/ contact_cfm, bounce sim.restitution (ContactBounce, only if > 0). `dWorldStep` (`world.step`, ODE's direct
"big matrix" LCP solver) is used: exact for these few rows, and unlike `quickStep` (which reorders its rows
with ODE's global random generator) free of hidden state, so results are bit-identical whatever ran
before. sim.solver_iterations, sim.max_joint_velocity and sim.slider_mass are unused.

`contacts(tolerance)`: ODE reports contact points only for penetrating geoms, so the tolerance is
measured on the geoms' axis-aligned bounding boxes instead: for a box, ODE's AABB bottom is exactly its
lowest corner, i.e. its signed distance to the ground plane (z = 0). A box with bottom <= tolerance is in
contact, depth = -(lowest bottom) clipped at 0. They are read after the step, so `contacts` describes
the state `read` returns (as the MuJoCo engine does).

psi is read as the trunk's rotation about z (atan2) and unwrapped against the previous read, so it is
continuous like the other engines' pitch joint; theta1..3 are ODE's hinge angles (within (-pi, pi]).
"""

from __future__ import annotations

import math
import sys
from types import ModuleType

from pipeline.sim.engine import Contacts, EngineUnavailable, State, Stepped
from pipeline.sim.spec import Physics

DEBIAN_DIST_PACKAGES = "/usr/lib/python3/dist-packages"
MISSING_ODE = "sim.engine=ode: needs ODE's Python bindings: apt-get install python3-pyode (Debian), see README"
TWO_PI = 2.0 * math.pi
COLLIDE_MARGIN = 1e-6  # [m] boxes whose AABB bottom is within this of the ground are passed to ode.collide


def load_ode() -> ModuleType:
    """Import PyODE's `ode`; if this interpreter lacks it, try Debian's python3-pyode build (for CPython
    3.11) from Debian's dist-packages, which is added to sys.path only for this import."""
    try:
        import ode
    except ImportError:
        added = DEBIAN_DIST_PACKAGES not in sys.path
        if added:
            sys.path.append(DEBIAN_DIST_PACKAGES)
        try:
            import ode
        except ImportError as err:
            raise EngineUnavailable(MISSING_ODE) from err
        finally:
            if added:
                sys.path.remove(DEBIAN_DIST_PACKAGES)
    return ode


def _quaternion(angle: float) -> tuple[float, float, float, float]:
    """ODE quaternion (w, x, y, z) of a turn by `angle` about z."""
    return (math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2))


class OdeEngine(Stepped):
    """One ODE world holding the ground and the robot; reused across designs via `reset`."""

    def __init__(self, sim: Physics):
        ode = self._ode = load_ode()
        self.robot = robot = sim.robot
        self.sim = sim
        cfg = sim.settings
        self.dt = float(sim.dt)
        world = self.world = ode.World()
        world.setGravity((0.0, -float(sim.gravity), 0.0))
        world.setERP(float(cfg.erp))
        world.setCFM(float(cfg.cfm))
        world.setContactSurfaceLayer(float(cfg.contact_surface_layer))
        self.group = ode.JointGroup()
        self.ground = ode.GeomPlane(None, (0.0, 1.0, 0.0), 0.0)

        zero = (0.0,) * 6
        coms = robot.link_com_positions(zero)
        self.bodies, self.geoms, self._geom_body = [], [], []
        for k, link in enumerate(robot.links):
            body = ode.Body(world)
            mass = ode.Mass()
            i = float(link.inertia)
            mass.setParameters(float(link.mass), 0.0, 0.0, 0.0, i, i, i, 0.0, 0.0, 0.0)
            body.setMass(mass)
            x, y = coms[k]
            body.setPosition((x, y, 0.0))
            for (cx, cy), sx, sy in link.boxes:
                geom = ode.GeomBox(None, (float(sx), float(sy), float(link.depth)))
                geom.setBody(body)
                geom.setOffsetPosition((cx - link.com[0], cy - link.com[1], 0.0))
                self.geoms.append(geom)
                self._geom_body.append(body)
            self.bodies.append(body)
        self.trunk = self.bodies[0]
        self.plane = ode.Plane2DJoint(world)
        self.plane.attach(self.trunk, None)
        self.hinges = []
        for i in range(3):
            hinge = ode.HingeJoint(world)
            hinge.attach(self.bodies[i], self.bodies[i + 1])
            x, y = robot.world_point(zero, 0, robot.joints[i])
            hinge.setAnchor((x, y, 0.0))
            hinge.setAxis((0.0, 0.0, -1.0))
            hinge.setParam(ode.ParamLoStop, float(robot.stop_lower[i]) + cfg.stop_margin)
            hinge.setParam(ode.ParamHiStop, float(robot.stop_upper[i]) - cfg.stop_margin)
            hinge.setParam(ode.ParamStopERP, float(cfg.stop_erp))
            hinge.setParam(ode.ParamStopCFM, float(cfg.stop_cfm))
            hinge.setParam(ode.ParamBounce, 0.0)
            self.hinges.append(hinge)
        foot_body = self.bodies[3]
        self._is_foot = [b is foot_body for b in self._geom_body]
        falls = [body for body, fall in zip(self.bodies, robot.fall, strict=True) if fall]  # Robot.fall
        self._is_fall = [any(b is f for f in falls) for b in self._geom_body]

        # surface of every contact joint
        mode = ode.ContactApprox1 | ode.ContactMu2 | ode.ContactSoftERP | ode.ContactSoftCFM
        self._bounce = float(sim.restitution)
        if self._bounce > 0:
            mode |= ode.ContactBounce
        self._mode = mode
        self._mu = float(sim.friction)
        self._contact_erp = float(cfg.contact_erp)
        self._contact_cfm = float(cfg.contact_cfm)
        self._bounce_vel = float(cfg.bounce_vel)
        self._max_contacts = int(cfg.max_contacts)
        self._psi = 0.0
        self._bottom: list[float] = []
        self.reset(robot.crouch_pose())

    # ----- Engine protocol -------------------------------------------------------------------
    def reset(self, q: State) -> None:
        """Place every body at q, at rest, and clear forces and contacts: ODE's dWorldStep keeps no
        other state (no warm start, no contact cache), so a design's run is independent of history."""
        angle = q[2]
        for k, ((x, y), body) in enumerate(zip(self.robot.link_com_positions(q), self.bodies, strict=True)):
            if k:
                angle += q[2 + k]
            body.setPosition((x, y, 0.0))
            body.setQuaternion(_quaternion(angle))
            body.setLinearVel((0.0, 0.0, 0.0))
            body.setAngularVel((0.0, 0.0, 0.0))
            body.setForce((0.0, 0.0, 0.0))
            body.setTorque((0.0, 0.0, 0.0))
        self.group.empty()
        self._psi = float(q[2])
        self._measure()

    def read(self) -> tuple[State, State]:
        trunk = self.trunk
        x, y, _ = trunk.getPosition()
        r = trunk.getRotation()
        raw = math.atan2(r[3], r[0])
        psi = self._psi + math.remainder(raw - self._psi, TWO_PI)
        self._psi = psi
        vx, vy, _ = trunk.getLinearVel()
        w = trunk.getAngularVel()[2]
        h1, h2, h3 = self.hinges
        return ((x, y, psi, h1.getAngle(), h2.getAngle(), h3.getAngle()),
                (vx, vy, w, h1.getAngleRate(), h2.getAngleRate(), h3.getAngleRate()))

    def set_friction(self, mu: float) -> None:
        self._mu = float(mu)

    def step(self, torques: tuple[float, float, float]) -> None:
        ode = self._ode
        for hinge, tau in zip(self.hinges, torques, strict=True):
            hinge.addTorque(tau)
        world, group, ground = self.world, self.group, self.ground
        for geom, body, bottom in zip(self.geoms, self._geom_body, self._bottom, strict=True):
            if bottom > COLLIDE_MARGIN:
                continue
            for contact in ode.collide(geom, ground)[:self._max_contacts]:
                contact.setMode(self._mode)
                contact.setMu(self._mu)
                contact.setMu2(0.0)
                contact.setSoftERP(self._contact_erp)
                contact.setSoftCFM(self._contact_cfm)
                if self._bounce > 0:
                    contact.setBounce(self._bounce)
                    contact.setBounceVel(self._bounce_vel)
                ode.ContactJoint(world, group, contact).attach(body, None)
        world.step(self.dt)
        group.empty()
        self._measure()

    def contacts(self, tolerance: float) -> Contacts:
        foot = body = False
        lowest = math.inf
        for bottom, is_foot, is_fall in zip(self._bottom, self._is_foot, self._is_fall, strict=True):
            if bottom <= tolerance:
                if is_foot:
                    foot = True
                elif is_fall:
                    body = True
                lowest = min(lowest, bottom)
        return Contacts(foot, body, max(0.0, -lowest) if lowest < math.inf else 0.0)

    def close(self) -> None:
        self.group.empty()

    # ----- internals ----------------------------------------------------------------------------
    def _measure(self) -> None:
        """Signed distance of every box to the ground: the bottom of its (exact, for a box) AABB."""
        self._bottom = [geom.getAABB()[2] for geom in self.geoms]

    # ----- checks -------------------------------------------------------------------------------
    def set_state(self, q: State, qd: State) -> None:
        """Place the robot at q moving with qd: the trunk from (x', z', psi'), then outward, each child's
        velocity from ODE's own velocity of the joint point on its parent (`getPointVel`)."""
        self.reset(q)
        trunk = self.trunk
        trunk.setLinearVel((qd[0], qd[1], 0.0))
        omega = qd[2]
        trunk.setAngularVel((0.0, 0.0, omega))
        for i, hinge in enumerate(self.hinges):
            parent, child = self.bodies[i], self.bodies[i + 1]
            ax, ay, _ = hinge.getAnchor()
            vx, vy, _ = parent.getPointVel((ax, ay, 0.0))
            omega += qd[3 + i]
            cx, cy, _ = child.getPosition()
            child.setLinearVel((vx - omega * (cy - ay), vy + omega * (cx - ax), 0.0))
            child.setAngularVel((0.0, 0.0, omega))

    def link_coms(self) -> list[tuple[float, float]]:
        """World (x, z) of every body's centre of mass (ODE's body origin) now."""
        return [tuple(body.getPosition()[:2]) for body in self.bodies]

    def kinetic_energy(self) -> float:
        """Sum of 0.5 m v^2 + 0.5 w^T I w over ODE's bodies, with ODE's masses and inertias [J]."""
        energy = 0.0
        for body in self.bodies:
            mass = body.getMass()
            v = body.getLinearVel()
            w = body.vectorFromWorld(body.getAngularVel())  # ODE's I is in the body frame
            iw = [sum(mass.I[r][c] * w[c] for c in range(3)) for r in range(3)]
            energy += 0.5 * mass.mass * sum(c * c for c in v) + 0.5 * sum(a * b for a, b in zip(w, iw, strict=True))
        return energy
