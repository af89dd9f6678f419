"""MuJoCo for the planar robot, built from the `Robot` model as an MJCF string.

The trunk body carries slide x, slide z and a pitch hinge at its centre of mass (MuJoCo's planar
pattern), then hip, knee and ankle hinges, every axis (0, -1, 0) so angles count as in
`pipeline.model.robot`; masses and inertias come from `Robot`, the boxes only collide with the ground.
Contacts and joint limits get a stiff `solref` (`sim.mujoco`): MuJoCo's default lets this 100 g robot's
stops give by many degrees. The wire is a spatial tendon through sites at P0a..P3a: `MuJoCoEngine` takes
Python torques (the tendon only checks the numpy wire), `MuJoCoWireEngine` runs the wire and the PD itself,
many designs per `mujoco.rollout` call (docs/engines.md).
"""

from __future__ import annotations

import copy
import ctypes
import functools
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from pipeline.config import ConfigError
from pipeline.model.robot import Link, Point, Robot, joint_torque
from pipeline.sim.engine import Contacts, State, Stepped, WireBlock
from pipeline.sim.spec import Physics, RunSpec

# MuJoCo-only settings live in `sim.mujoco` (conf/sim/mujoco.yaml explains each choice).
# MuJoCo 4 redefined the geom attributes (changelog "margin and gap"): `margin` inflates the surface
# (force at dist < margin), `gap` is a force-free detection buffer beyond it, both summed over the two
# geoms; so the ground gets gap = detect_margin, margin 0. MuJoCo 3 detected at dist < margin and pushed
# at dist < margin - gap (max over the geoms): there margin = gap = detect_margin.
MUJOCO_4 = int(mujoco.__version__.split(".")[0]) >= 4

# A blow-up is the outcome rules' to judge (category `unstable`); MuJoCo's own note of it, printed from C,
# would only interleave with a long study's progress lines.
mujoco.set_mju_user_warning(lambda message: None)

LINK_BODIES = ("trunk", "thigh", "shank", "foot")
WIRE_SITES = ("p0a", "p1a", "p2a", "p3a")


def set_profiler(enabled: bool) -> None:
    """Switch MuJoCo's built-in profiler (`mjData.timer`) on or off, for the whole process. MuJoCo
    times its pipeline stages only while the callback `mjcb_time` is installed, and the Python
    bindings install a wall-clock one by default: many clock reads per step, a large share of this small
    robot's step (docs/performance.md). Off writes NULL into `mjcb_time`, MuJoCo's own default (no timing,
    nothing else changes); on restores the bindings' default (`mujoco.set_mjcb_time(None)` does that).
    Timers are no part of the simulation state: results are bit-identical either way."""
    if enabled:
        mujoco.set_mjcb_time(None)
        return
    pointer = _mjcb_time()
    if pointer is not None:  # no library found: the profiler stays on, results are the same
        pointer.value = None


@functools.cache
def _mjcb_time() -> ctypes.c_void_p | None:
    """MuJoCo's global `mjcb_time` in the library the bindings loaded (opening a loaded library again
    gives the same one)."""
    folder = Path(mujoco.__file__).parent
    for path in [*sorted(folder.glob("libmujoco.so*")), *sorted(folder.glob("libmujoco*.dylib")),
                 folder / "mujoco.dll"]:
        try:
            return ctypes.c_void_p.in_dll(ctypes.CDLL(str(path)), "mjcb_time")
        except (OSError, ValueError):
            continue
    return None


def _ground_buffer(distance: float) -> str:
    """The ground's margin/gap attributes: contacts detected within `distance`, force only on contact."""
    return f'margin="0" gap="{_f(distance)}"' if MUJOCO_4 else f'margin="{_f(distance)}" gap="{_f(distance)}"'


def _f(v: float) -> str:
    return repr(float(v))


def _xz(p: Point, origin: Point) -> str:
    """Sigma0 point p relative to a body frame origin, as an MJCF 'x y z' (Sigma0 Y -> world z)."""
    return f"{_f(p[0] - origin[0])} 0 {_f(p[1] - origin[1])}"


def _body_content(link: Link, origin: Point, friction: float) -> str:
    inertia = _f(link.inertia)
    parts = [f'<inertial pos="{_xz(link.com, origin)}" mass="{_f(link.mass)}" '
             f'diaginertia="{inertia} {inertia} {inertia}"/>']
    for j, ((cx, cy), sx, sy) in enumerate(link.boxes):
        parts.append(f'<geom name="{link.name}{j}" class="robot" type="box" pos="{_xz((cx, cy), origin)}" '
                     f'size="{_f(sx / 2)} {_f(link.depth / 2)} {_f(sy / 2)}" friction="{_f(friction)} 0 0"/>')
    return "".join(parts)


def _ground_pairs(robot: Robot, sim: Physics, solref: str, solimp: str) -> str:
    """One explicit contact pair between the ground and every robot box, with the parameters MuJoCo
    would mix from the two geoms (friction max 0.8 sliding / 0 torsional / 0 rolling, margin and gap
    summed: the ground's); no dynamic collision, so no broad phase."""
    friction = f"{_f(sim.friction)} {_f(sim.friction)} 0 0 0"
    return "".join(f'<pair geom1="ground" geom2="{link.name}{j}" condim="3" friction="{friction}" solref="{solref}" '
                   f'solimp="{solimp}" {_ground_buffer(sim.settings.detect_margin)}/>'
                   for link in robot.links for j in range(len(link.boxes)))


def robot_mjcf(robot: Robot, sim: Physics, p1a: Point | None = None, p2a: Point | None = None,
               actuated: bool = False, crouch_tension: float | None = None) -> str:
    """MJCF of the planar robot on a ground plane. Body frames: the trunk's at its centre of mass,
    thigh, shank and foot at their proximal joints, all axes aligned with Sigma0 (X, Y -> x, z).
    The wire's pulley sites default to the hip and knee axes; each run moves them (`MuJoCoModel._move_sites`).
    `actuated` adds a motor on the wire (control = -tension: a tendon force shortens it for negative
    values), position actuators at hip, knee, ankle with the PD gains of Section 3.1 (control = the
    crouch angles), and sensors for the wire's length and the actuator torque at each joint;
    `crouch_tension` (actuated only) a keyframe "crouch": at rest in the crouch, the wire at that tension."""
    trunk = robot.links[0]
    origins = [trunk.com, *robot.joints]
    p1a = robot.joints[0] if p1a is None else p1a
    p2a = robot.joints[1] if p2a is None else p2a
    wire_points = (robot.p0a, p1a, p2a, robot.p3a)
    solref = f"{_f(sim.settings.time_constant(sim.dt))} {_f(sim.settings.solref_dampratio)}"
    solimp = " ".join(_f(v) for v in sim.settings.solimp)
    pairs = sim.settings.ground_pairs
    disabled = "".join(f' {flag}="disable"' for flag in sim.settings.disable)  # MJCF <flag> names
    parts = [
        '<mujoco model="jumpwire">',
        '<compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
        f'<option timestep="{_f(sim.dt)}" gravity="0 0 {_f(-sim.gravity)}" integrator="{sim.settings.integrator}" '
        f'cone="{sim.settings.cone}" iterations="{int(sim.solver_iterations)}" '
        f'tolerance="{_f(sim.settings.solver_tolerance)}">'
        f'<flag warmstart="{"enable" if sim.settings.warmstart else "disable"}"{disabled}/></option>',
        "<default>",
        f'<joint damping="0" armature="0" frictionloss="0" margin="{_f(sim.settings.limit_margin)}" '
        f'solreflimit="{solref}" solimplimit="{solimp}"/>',
        f'<geom solref="{solref}" solimp="{solimp}" condim="3" margin="0" gap="0"/>',
        f'<default class="robot"><geom contype="{0 if pairs else 1}" conaffinity="0"/></default>',
        "</default>",
        "<worldbody>",
        f'<geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="{0 if pairs else 1}" '
        f'friction="{_f(sim.friction)} 0 0" {_ground_buffer(sim.settings.detect_margin)}/>',
        '<body name="trunk" pos="0 0 0">',
        '<joint name="slide_x" type="slide" axis="1 0 0" limited="false"/>',
        '<joint name="slide_z" type="slide" axis="0 0 1" limited="false"/>',
        '<joint name="pitch" type="hinge" axis="0 -1 0" limited="false"/>',
        _body_content(trunk, origins[0], sim.friction),
        f'<site name="p0a" pos="{_xz(wire_points[0], origins[0])}"/>',
    ]
    for i, name in enumerate(("hip", "knee", "ankle")):
        link, parent_origin, origin = robot.links[i + 1], origins[i], origins[i + 1]
        lo, hi = robot.stop_lower[i], robot.stop_upper[i]
        parts += [
            f'<body name="{link.name}" pos="{_xz(origin, parent_origin)}">',
            f'<joint name="{name}" type="hinge" axis="0 -1 0" limited="true" range="{_f(lo)} {_f(hi)}"/>',
            _body_content(link, origin, sim.friction),
            f'<site name="{WIRE_SITES[i + 1]}" pos="{_xz(wire_points[i + 1], origin)}"/>',
        ]
    parts += ["</body>"] * 4
    parts.append("</worldbody>")
    if pairs:
        parts.append(f"<contact>{_ground_pairs(robot, sim, solref, solimp)}</contact>")
    parts += [
        '<tendon><spatial name="wire" limited="false" stiffness="0" damping="0">',
        *(f'<site site="{s}"/>' for s in WIRE_SITES),
        "</spatial></tendon>",
    ]
    if actuated:
        parts += ['<actuator><motor name="wire" tendon="wire" gear="1"/>',
                  *(f'<position joint="{name}" kp="{_f(robot.kp)}" kv="{_f(robot.kd)}"/>'
                    for name in ("hip", "knee", "ankle")),
                  '</actuator><sensor><tendonpos tendon="wire"/>',
                  *(f'<jointactuatorfrc joint="{name}"/>' for name in ("hip", "knee", "ankle")),
                  '<tendonvel tendon="wire"/></sensor>']
    if actuated and crouch_tension is not None:
        qpos = " ".join(_f(v) for v in robot.crouch_pose())
        ctrl = " ".join(_f(v) for v in (-crouch_tension, *robot.crouch))
        parts.append(f'<keyframe><key name="crouch" qpos="{qpos}" ctrl="{ctrl}"/></keyframe>')
    parts.append("</mujoco>")
    return "".join(parts)


class MuJoCoModel:
    """One compiled MjModel/MjData pair for the ground and the robot, and the checks every MuJoCo
    engine offers against the numpy model (wire length and Jacobian, link CoMs, kinetic energy)."""

    def __init__(self, sim: Physics, actuated: bool, xml: str | None = None):
        if sim.restitution != 0:
            raise ConfigError(f"sim.restitution={sim.restitution}: the mujoco engine has no restitution (must be 0)")
        self.robot = robot = sim.robot
        self.sim = sim
        self.xml = robot_mjcf(robot, sim, actuated=actuated) if xml is None else xml  # given: a kit's, read back
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self._scratch = mujoco.MjData(self.model)  # for wire queries; never disturbs the simulation
        set_profiler(sim.settings.profiler)
        m = self.model
        self.ground = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ground")
        self.foot = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "foot")
        self.bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in LINK_BODIES]
        self.sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in WIRE_SITES]
        self._site_origins = [robot.links[0].com, *robot.joints]
        # The pulley sites start on the joint axes, i.e. at their bodies' origins, which the compiler
        # flags as "same frame" and kinematics then never reads site_pos again: clear the flag (for all
        # four: a run may move any wire point).
        m.site_sameframe[self.sites] = 0
        self._margin = sim.settings.detect_margin
        self._geom_body = m.geom_bodyid.tolist()
        self._fall_bodies = frozenset(b for b, fall in zip(self.bodies, robot.fall, strict=True) if fall)
        self._split = m.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4

    def _place(self, q: State) -> None:
        """Put `data` at q, at rest, with kinematics and contacts of that state computed."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)  # zero velocities, warm starts, applied forces, time
        d.qpos[:] = q
        if self._split:
            mujoco.mj_step1(m, d)
        else:
            mujoco.mj_forward(m, d)

    @staticmethod
    def _set_friction(model: mujoco.MjModel, mu: float) -> None:
        """Sliding friction of every geom (MuJoCo takes the larger of a contact's two geoms) and of the
        explicit ground pairs (both sliding directions, as `_ground_pairs` writes them)."""
        model.geom_friction[:, 0] = mu
        model.pair_friction[:, :2] = mu

    def _move_sites(self, model: mujoco.MjModel, points: dict[int, Point]) -> None:
        """Put wire sites of `model` (0..3: P0a..P3a) at the given points, Sigma0 at theta = 0 [m]."""
        for i, p in points.items():
            origin = self._site_origins[i]
            model.site_pos[self.sites[i]] = (p[0] - origin[0], 0.0, p[1] - origin[1])

    def wire_state(self, q: State, p1a: Point, p2a: Point) -> tuple[float, np.ndarray]:
        """MuJoCo's wire length [m] and its gradient dL/dq (nv = 6) at q, for pulleys P1a, P2a."""
        self._move_sites(self.model, {1: p1a, 2: p2a})
        d = self._scratch
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        mujoco.mj_tendon(self.model, d)
        return float(d.ten_length[0]), self._tendon_jacobian(d)

    def _tendon_jacobian(self, d: mujoco.MjData) -> np.ndarray:
        """Row 0 of the tendon Jacobian, dense; MuJoCo >= 4 stores it sparse (CSR, model.ten_J_*)."""
        m = self.model
        if d.ten_J.ndim == 2:
            return np.array(d.ten_J[0], dtype=float)
        jac = np.zeros(m.nv)
        adr, nnz = m.ten_J_rowadr[0], m.ten_J_rownnz[0]
        jac[m.ten_J_colind[adr:adr + nnz]] = d.ten_J[adr:adr + nnz]
        return jac

    def tendon_generalized_force(self, q: State, p1a: Point, p2a: Point, tension: float) -> np.ndarray:
        """Generalised force of a wire under tension T at q: -T dL/dq over (x, z, psi, hip, knee, ankle)."""
        return -tension * self.wire_state(q, p1a, p2a)[1]

    def link_coms(self, q: State) -> list[Point]:
        """World (x, z) of every link's centre of mass at q, from MuJoCo's kinematics."""
        d = self._scratch
        d.qpos[:] = q
        mujoco.mj_kinematics(self.model, d)
        return [(float(d.xipos[b][0]), float(d.xipos[b][2])) for b in self.bodies]

    def kinetic_energy(self, q: State, qd: State) -> float:
        """0.5 qd^T M(q) qd [J] from MuJoCo's mass matrix."""
        m, d = self.model, self._scratch
        d.qpos[:] = q
        d.qvel[:] = qd
        mujoco.mj_forward(m, d)
        v = np.asarray(qd, dtype=float)
        mv = np.zeros(m.nv)
        mujoco.mj_mulM(m, d, mv, v)
        return 0.5 * float(v @ mv)


class MuJoCoEngine(MuJoCoModel, Stepped):
    """MuJoCo driven by joint torques computed in Python (`TorqueEngine`); reused across designs via
    `reset`."""

    def __init__(self, sim: Physics):
        super().__init__(sim, actuated=False)
        self.reset(self.robot.crouch_pose())

    def reset(self, q: State) -> None:
        self._place(q)

    def set_friction(self, mu: float) -> None:
        self._set_friction(self.model, mu)

    def read(self) -> tuple[State, State]:
        d = self.data
        return tuple(d.qpos.tolist()), tuple(d.qvel.tolist())

    def step(self, torques: tuple[float, float, float]) -> None:
        m, d = self.model, self.data
        d.qfrc_applied[3:] = torques
        if self._split:
            mujoco.mj_step2(m, d)
            mujoco.mj_step1(m, d)
        else:  # RK4 cannot be split (mj_step2 falls back to Euler): step, then collide at the new state
            mujoco.mj_step(m, d)
            mujoco.mj_kinematics(m, d)
            mujoco.mj_collision(m, d)

    def contacts(self, tolerance: float) -> Contacts:
        m, d = self.model, self.data
        if tolerance > self._margin:  # detect further out; contacts inside the gap stay forceless
            self._margin = float(tolerance)
            m.geom_gap[self.ground] = self._margin
            m.pair_gap[:] = self._margin  # explicit ground pairs (sim.mujoco.ground_pairs) carry their own
            if not MUJOCO_4:
                m.geom_margin[self.ground] = self._margin
                m.pair_margin[:] = self._margin
            mujoco.mj_setConst(m, self._scratch)  # body margins for the mid-phase filter (changelog)
            if self._split:
                mujoco.mj_step1(m, d)
            else:
                mujoco.mj_forward(m, d)
        n = d.ncon
        foot = body = False
        depth = 0.0
        if n:
            con = d.contact
            bodyid, falls = self._geom_body, self._fall_bodies
            for dist, g1, g2 in zip(con.dist[:n].tolist(), con.geom1[:n].tolist(), con.geom2[:n].tolist(),
                                    strict=True):
                if dist > tolerance:
                    continue
                b = bodyid[g2 if g1 == self.ground else g1]
                if b == self.foot:
                    foot = True
                elif b in falls:
                    body = True
                depth = max(depth, -dist)
        return Contacts(foot, body, depth)

    def close(self) -> None:
        pass


class MuJoCoWireEngine(MuJoCoModel):
    """MuJoCo running the jump's wire and PD itself (`NativeWire`): the spatial tendon carries a motor
    whose control is the tension, the PD of Section 3.1 are position actuators, and `rollout` steps
    blocks of many designs at once in C through `mujoco.rollout`, one model copy per slot (designs
    differ only in their pulley sites). MuJoCo computes the same generalised force -T dL/dq as the
    Python `wire` model (tests/test_engine_mujoco.py) and, with the `Euler` integrator, applies
    actuator forces explicitly at the start of a step as the Python torques are (`implicitfast`
    would integrate the PD's damping implicitly). A slot's state is (time, qpos, qvel) only: with
    the solver's warm start off (sim.mujoco.warmstart) that is all a step depends on, so a block
    re-run from a checkpoint, or a design run beside others, gives the same numbers as any other."""

    def __init__(self, sim: Physics, capacity: int = 1, xml: str | None = None):
        if sim.settings.warmstart:  # config.validate says so on the command line
            raise ConfigError("sim.mujoco.warmstart=true: the native wire needs the warm start off")
        super().__init__(sim, actuated=True, xml=xml)
        self._place(self.robot.crouch_pose())  # the data rollout works in starts from the crouch too
        m = self.model
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        size = mujoco.mj_stateSize(m, self._spec)
        if size != 1 + m.nq + m.nv:  # time, qpos, qvel: no activations, mocap or plugins in this model
            raise RuntimeError(f"unexpected MuJoCo physics state size {size}")
        self._pool = rollout.Rollout(nthread=0)  # runs on the calling thread; workers are processes
        self.capacity = capacity
        self._models = [m] + [copy.copy(m) for _ in range(capacity - 1)]
        self._crouch = np.tile(self.robot.crouch, (capacity, 1))  # each slot's PD target: its robot's crouch
        self._body = [self._body_of(self.robot)] * capacity  # what each slot's model holds
        self._joints = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ("hip", "knee", "ankle")]
        self._begin = np.zeros((capacity, size))
        self._switches = (self.robot.kp_flight, self.robot.kd_flight) != (self.robot.kp, self.robot.kd)
        self._flight = [False] * capacity  # which gains each slot's model holds

    def load(self, slot: int, spec: RunSpec) -> None:
        model = self._models[slot]
        self._move_sites(model, {0: spec.p0a, 1: spec.p1a, 2: spec.p2a, 3: spec.p3a})
        self._set_friction(model, spec.physics.friction)
        body = self._body_of(spec.robot)
        if body != self._body[slot]:
            self._set_body(slot, spec.robot)
            self._body[slot] = body

    @staticmethod
    def _body_of(robot: Robot) -> tuple:
        """What a slot's model takes from its run's robot (masses, inertias, crouch, stops)."""
        return (tuple((link.mass, link.inertia) for link in robot.links), robot.crouch, robot.stop_lower,
                robot.stop_upper)

    def _set_body(self, slot: int, robot: Robot) -> None:
        """The slot's link masses and inertias (then the constants MuJoCo derives from them, `mj_setConst`),
        joint stops and PD target: a member with other masses or another crouch needs no new model."""
        model = self._models[slot]
        for b, link in zip(self.bodies, robot.links, strict=True):
            model.body_mass[b] = link.mass
            model.body_inertia[b] = link.inertia
        for j, lo, hi in zip(self._joints, robot.stop_lower, robot.stop_upper, strict=True):
            model.jnt_range[j] = (lo, hi)
        mujoco.mj_setConst(model, self._scratch)
        self._crouch[slot] = robot.crouch

    def start(self, q: State, slot: int) -> None:
        self._begin[slot] = 0.0
        self._begin[slot, 1:1 + self.model.nq] = q
        self._gains(slot, flight=False)

    def _gains(self, slot: int, flight: bool) -> None:
        """The slot's PD actuators with the push-off or the flight gains (position actuators: gain kp,
        bias -kp q - kv qd)."""
        if self._flight[slot] == flight:
            return
        r, m = self.robot, self._models[slot]
        kp, kd = (r.kp_flight, r.kd_flight) if flight else (r.kp, r.kd)
        m.actuator_gainprm[1:4, 0] = kp
        m.actuator_biasprm[1:4, 1] = -kp
        m.actuator_biasprm[1:4, 2] = -kd
        self._flight[slot] = flight

    def state(self, slot: int) -> tuple[State, State]:
        nq = self.model.nq
        return tuple(self._begin[slot, 1:1 + nq].tolist()), tuple(self._begin[slot, 1 + nq:].tolist())

    def rollout(self, slots: list[int], tensions: np.ndarray, torques: np.ndarray | None = None,
                flight: np.ndarray | None = None) -> WireBlock:
        m, (k, n) = self.model, tensions.shape
        if flight is not None and self._switches:
            for slot, up in zip(slots, flight.tolist(), strict=True):
                self._gains(slot, up)
        ctrl = np.empty((k, n, m.nu))
        ctrl[:, :, 0] = -tensions
        ctrl[:, :, 1:] = self._crouch[slots, None, :]
        state = np.empty((k, n, self._begin.shape[1]))
        sensors = np.empty((k, n, m.nsensordata))
        begin = self._begin[slots]
        self._simulate(slots, begin, ctrl, state, sensors)
        self._begin[slots] = state[:, -1]
        nq = m.nq
        q, qd = state[:, :, 1:1 + nq], state[:, :, 1 + nq:]
        rows = np.ones(k, bool) if torques is None else torques
        # MuJoCo evaluates sensors before integrating: row s belongs to the state step s starts from
        theta = np.concatenate((begin[rows, None, 4:1 + nq], q[rows, :-1, 3:]), axis=1)
        rate = np.concatenate((begin[rows, None, 4 + nq:], qd[rows, :-1, 3:]), axis=1)
        wire = np.zeros((k, n, 3))
        target = self._crouch[np.asarray(slots)[rows], None, :]
        wire[rows] = sensors[rows, :, 1:4] - joint_torque(0.0, self.robot.kp, self.robot.kd, target, theta, rate)
        return WireBlock(q, qd, sensors[:, :, 0], wire, state, sensors[:, :, 4])

    def _simulate(self, slots: list[int], begin: np.ndarray, ctrl: np.ndarray, state: np.ndarray,
                  sensors: np.ndarray) -> None:
        """The slots' steps in C: states and sensor values into `state`, `sensors`."""
        self._pool.rollout([self._models[s] for s in slots], [self.data], begin, ctrl,
                           control_spec=mujoco.mjtState.mjSTATE_CTRL.value, skip_checks=True, nstep=ctrl.shape[1],
                           initial_warmstart=None, state=state, sensordata=sensors)

    def checkpoint(self, slots: list[int]) -> np.ndarray:
        return self._begin[slots]

    def restore(self, slots: list[int], checkpoint: np.ndarray) -> None:
        self._begin[slots] = checkpoint

    def close(self) -> None:
        self._pool.close()
