"""ODE (the Open Dynamics Engine, the paper's engine) for the planar robot, through PyODE.

ODE's x-y plane is our sagittal x-z plane (gravity along -y); a Plane2D joint keeps the trunk in it.
Bodies have their origins at their centres of mass, with masses and inertias from `Robot`; hip, knee and
ankle are hinges about (0, 0, -1), so ODE's angles and torques are exactly theta and the joint torques, with
stops `sim.ode.stop_margin` inside the robot's. Only robot-ground pairs collide (`ode.collide` per box near
the ground, contact joints emptied every step); `world.step` is ODE's direct solver, free of hidden state,
so results are bit-identical whatever ran before. ODE reports contacts only once boxes overlap, so
`contacts(tolerance)` measures each box's exact bounding box against the ground (docs/engines.md).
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
