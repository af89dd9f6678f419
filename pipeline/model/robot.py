"""The robot of Table 1 in SI units: geometry, planar kinematics and mechanical energy.

Sigma0 (Section 2.1) is fixed to the trunk, origin at its tip, Y up the trunk, X forward; theta1..3 are
relative joint angles (hip, knee, ankle), counter-clockwise in the (X, Y) plane, and at theta = 0 every
link, the foot included, points down (-Y): the paper's toe kinematics. The world is the sagittal plane
(x forward, z up); q = (x, z, psi, theta1, theta2, theta3) with (x, z) the trunk's centre of mass and psi
the lean of Sigma0's Y axis, as every engine parameterises the robot. The foot box, heel, toe and the
links whose ground contact is a fall are our choices (docs/physics.md); `Robot.place` is the one
kinematics every rule, recording and analysis reads.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from pipeline.config import FALL_PARTS, RobotConfig
from pipeline.model import paper

MM = 1e-3
LINKS = ("trunk", "thigh", "shank", "foot")
PARTS_OF_LINK = (("trunk", "actuator"), ("thigh",), ("shank",), ("foot",))  # `outcome.fall_links` names
Point = tuple[float, float]
Pose = tuple[tuple[complex, complex, complex, complex], tuple[complex, complex, complex, complex]]


def box_corners(centre: Point, sx: float, sy: float) -> list[Point]:
    """The four corners of an axis-aligned sx x sy box (Sigma0 at theta = 0), counter-clockwise."""
    cx, cy = centre
    return [(cx - sx / 2, cy - sy / 2), (cx + sx / 2, cy - sy / 2), (cx + sx / 2, cy + sy / 2),
            (cx - sx / 2, cy + sy / 2)]


def _rotate(p: Point, angle: float) -> Point:
    c, s = math.cos(angle), math.sin(angle)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def _box_inertia(mass: float, a: float, b: float) -> float:
    """Moment of inertia of an a x b box about its centre, axis perpendicular to the plane."""
    return mass * (a * a + b * b) / 12.0


class Clearances(NamedTuple):
    """Lowest point [m] above the ground, per placed state, of the foot, of the links whose contact is a
    fall (+inf if none is), and of every box (the deepest penetration is -lowest)."""

    foot: np.ndarray
    fall: np.ndarray
    lowest: np.ndarray


class Placement(NamedTuple):
    """Links placed in the world for n states: the world point of the body-fixed point p (Sigma0 at
    theta = 0, complex x + i y) on link k is rot[:, k] * (p - joint_k) + shift[:, k] (complex x + i z),
    joint_k being link k's frame origin (Sigma0's origin for the trunk, else its proximal joint)."""

    rot: np.ndarray  # (n x 4) e^{i angle} of each link in the world
    shift: np.ndarray  # (n x 4) world position of each link's frame origin


@dataclass(frozen=True)
class Link:
    """One rigid link: mass [kg], in-plane inertia about its CoM [kg m^2], and its geometry in
    Sigma0 at theta = 0 [m]: centre of mass and a list of collision boxes (centre, size x, size y)."""

    name: str
    mass: float
    inertia: float
    com: Point
    boxes: tuple[tuple[Point, float, float], ...]
    depth: float


@dataclass(frozen=True)
class Robot:
    """Everything about the robot that does not depend on the pulley design, in SI units."""

    links: tuple[Link, ...]  # trunk (with actuator), thigh, shank, foot
    joints: tuple[Point, Point, Point]  # hip, knee, ankle in Sigma0 at theta = 0
    lengths: tuple[float, float, float, float]  # l1..l4
    p0a: Point
    p3a: Point
    heel: Point  # ground-side corners of the foot, Sigma0 at theta = 0
    toe: Point
    crouch: tuple[float, float, float]  # rad
    stop_lower: tuple[float, float, float]
    stop_upper: tuple[float, float, float]
    kp: float  # the PD of Section 3.1 while the foot is on the ground ...
    kd: float
    kp_flight: float  # ... and after lift-off (the same unless a builder's landing controller differs)
    kd_flight: float
    fall: tuple[bool, bool, bool, bool] = (True, True, True, False)  # per link: its ground contact is a fall
    name: str = "paper"  # the robot's config (`robot.name`)
    differs: tuple[str, ...] = ()  # where it differs from the paper's robot (`pipeline.model.paper.differences`)

    def __post_init__(self) -> None:
        # Complex-number copies of the geometry for `pose` (per step) and the trajectory arrays.
        refs = (0j, *(complex(*j) for j in self.joints))
        mass = sum(link.mass for link in self.links)
        object.__setattr__(self, "_refs", refs)
        object.__setattr__(self, "_mass", mass)
        object.__setattr__(self, "_heel_off", complex(*self.heel) - refs[3])
        object.__setattr__(self, "_toe_off", complex(*self.toe) - refs[3])
        object.__setattr__(self, "_trunk_com", complex(*self.links[0].com))
        corners = [(k, complex(*corner) - refs[k]) for k, link in enumerate(self.links) for box in link.boxes
                   for corner in box_corners(*box)]
        # the same geometry as arrays over the links, for `place` and the trajectory functions
        object.__setattr__(self, "_corner_link", np.array([k for k, _ in corners]))
        object.__setattr__(self, "_corner_offsets", np.array([c for _, c in corners]))
        object.__setattr__(self, "_corner_fall", np.array([self.fall[k] for k, _ in corners]))
        object.__setattr__(self, "_links_to_next", (refs[1], refs[2] - refs[1], refs[3] - refs[2]))
        object.__setattr__(self, "_com_local", np.array([complex(*link.com) - refs[k]
                                                         for k, link in enumerate(self.links)]))
        object.__setattr__(self, "_masses", np.array([link.mass for link in self.links]))
        object.__setattr__(self, "_inertias", np.array([link.inertia for link in self.links]))
        object.__setattr__(self, "_shares", self._masses / mass)
        object.__setattr__(self, "_com_offsets", self._com_local * self._shares)

    @property
    def mass(self) -> float:
        return self._mass

    # ----- the variations of a built robot an ensemble draws (pipeline/ensembles/factors.py) ---------
    def with_link_masses(self, scales: Sequence[float]) -> Robot:
        """The robot with each link's mass scaled, its inertia by the same factor and its centre of mass
        kept (the material differs, not the shape)."""
        links = tuple(replace(link, mass=link.mass * float(s), inertia=link.inertia * float(s))
                      for link, s in zip(self.links, scales, strict=True))
        return replace(self, links=links)

    def with_crouch(self, offsets: Sequence[float]) -> Robot:
        """The robot with each crouch angle moved by offsets[i] [rad], and with it the joint stop it rests
        on (the folding side's); a stop elsewhere stays."""
        def moved(stops: tuple[float, float, float]) -> tuple[float, float, float]:
            return tuple(s + float(d) if math.isclose(s, c, abs_tol=1e-12) else s  # type: ignore[return-value]
                         for s, c, d in zip(stops, self.crouch, offsets, strict=True))

        crouch = tuple(c + float(d) for c, d in zip(self.crouch, offsets, strict=True))
        return replace(self, crouch=crouch, stop_lower=moved(self.stop_lower), stop_upper=moved(self.stop_upper))

    def frame(self) -> Robot:
        """The robot without what an engine sets per slot (link masses and inertias, crouch, joint stops;
        `NativeWireEngine.load`): robots with equal frames share one such engine."""
        unit = tuple(replace(link, mass=1.0, inertia=1.0) for link in self.links)
        zero = (0.0, 0.0, 0.0)
        return replace(self, links=unit, crouch=zero, stop_lower=zero, stop_upper=zero)

    # ----- the kinematics: every link placed for whole blocks of states ---------------------------
    @staticmethod
    def link_angles(q: np.ndarray) -> np.ndarray:
        """Absolute angle [rad] of each link (n x 4) in the world for every row of q (n x 6)."""
        angles = np.empty((len(q), 4))
        angles[:, 0] = q[:, 2]
        angles[:, 1:] = q[:, 2:3] + _running_sum(q[:, 3:6])
        return angles

    def place(self, q: np.ndarray) -> Placement:
        """World placement of the four links for every row of q (n x 6)."""
        rot = np.exp(1j * self.link_angles(q))
        shift = np.empty((len(q), 4), dtype=complex)
        shift[:, 0] = q[:, 0] + 1j * q[:, 1] - rot[:, 0] * self._trunk_com
        for k in (1, 2, 3):  # each frame origin is the previous link's joint
            shift[:, k] = shift[:, k - 1] + rot[:, k - 1] * self._links_to_next[k - 1]
        return Placement(rot, shift)

    def place_in_sigma0(self, theta: np.ndarray) -> Placement:
        """The links placed in Sigma0 (the trunk's frame) for rows of joint angles (n x 3)."""
        theta = np.asarray(theta, dtype=float).reshape(-1, 3)
        q = np.zeros((len(theta), 6))
        q[:, 0], q[:, 1], q[:, 3:] = self._trunk_com.real, self._trunk_com.imag, theta
        return self.place(q)

    def points(self, place: Placement, link: int, p: Point | list[Point]) -> np.ndarray:
        """World positions (n x m, complex x + i z) of the body-fixed points p on `link` (Sigma0 at
        theta = 0), one row per placed state."""
        local = np.array([complex(*xy) for xy in np.asarray(p, dtype=float).reshape(-1, 2)]) - self._refs[link]
        return place.rot[:, link, None] * local + place.shift[:, link, None]

    def corners(self, place: Placement) -> tuple[np.ndarray, np.ndarray]:
        """World positions (n x m complex) of every collision box's corners (`box_corners` order, box
        by box, link by link), and the link of each (m)."""
        return (place.rot[:, self._corner_link] * self._corner_offsets + place.shift[:, self._corner_link],
                self._corner_link)

    def coms(self, place: Placement) -> np.ndarray:
        """World position (complex) of the whole robot's centre of mass per placed state."""
        return (place.rot * self._com_offsets + place.shift * self._shares).sum(axis=1)

    def heights_of(self, place: Placement) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World heights [m] of heel, toe and the centre of mass per placed state."""
        rot, shift = place
        foot = rot[:, 3], shift[:, 3]
        return ((foot[0] * self._heel_off + foot[1]).imag, (foot[0] * self._toe_off + foot[1]).imag,
                self.coms(place).imag)

    def clearances(self, place: Placement) -> tuple[np.ndarray, np.ndarray]:
        """Lowest point [m] of the foot and of the links whose contact is a fall (by default trunk,
        actuator, thigh, shank) above the ground, per placed state: a box's lowest point is one of its
        corners, so this is the exact box-plane distance that an engine's contact query measures."""
        low = self.ground_clearances(place)
        return low.foot, low.fall

    def ground_clearances(self, place: Placement) -> Clearances:
        """`clearances` and the lowest point of any box, from one placement of the corners."""
        z = self.corners(place)[0].imag
        foot, fall = self._corner_link == 3, self._corner_fall
        lowest_fall = z[:, fall].min(axis=1) if fall.any() else np.full(len(z), np.inf)
        return Clearances(z[:, foot].min(axis=1), lowest_fall, z.min(axis=1))

    def energies(self, place: Placement, qd: np.ndarray, gravity: float) -> tuple[np.ndarray, np.ndarray]:
        """(kinetic, gravitational potential) energy [J] of the links per placed state and rates qd.

        A point w on link k moves with w' = c' + sum_{j <= k} omega_j i (w - A_j) (complex plane), where
        A_0 is the trunk CoM (omega_0 = psi') and A_j the world position of joint j (omega_j = theta_j')."""
        rot, shift = place
        coms = rot * self._com_local + shift  # (n x 4) link centres of mass
        pivots = shift.copy()
        pivots[:, 0] = coms[:, 0]
        rates = qd[:, 2:6]
        spin = _running_sum(rates)  # absolute angular rate of each link
        moment = _running_sum(rates * pivots)
        velocity = (qd[:, 0] + 1j * qd[:, 1])[:, None] + 1j * (coms * spin - moment)
        # elementwise products and sums, not matrix products: BLAS would spin up threads for these tiny
        # shapes (one process then burned two cores for the work of one)
        kinetic = ((velocity.real**2 + velocity.imag**2) * (0.5 * self._masses) + spin**2 * (0.5 * self._inertias))
        return _row_sum(kinetic), _row_sum(coms.imag * (gravity * self._masses))

    def mechanical_energy(self, q: tuple[float, ...], qd: tuple[float, ...], gravity: float) -> tuple[float, float]:
        """(kinetic, gravitational potential) energy [J] of the robot's links at one state (q, qd)."""
        kinetic, potential = self.energies(self.place(np.array([q], dtype=float)), np.array([qd], dtype=float),
                                           gravity)
        return float(kinetic[0]), float(potential[0])

    # ----- the same placement for one state, as the stepping and the engines need it -----------------
    def pose(self, theta: tuple[float, float, float]) -> Pose:
        """(origins, rotations e^{i phi}) of the four link frames in Sigma0 for one state, in Python
        complex numbers: the wire torque needs this every simulated step, where numpy costs more than
        the arithmetic (tests/test_robot.py holds it to `place_in_sigma0`)."""
        r1 = complex(math.cos(theta[0]), math.sin(theta[0]))
        r2 = r1 * complex(math.cos(theta[1]), math.sin(theta[1]))
        r3 = r2 * complex(math.cos(theta[2]), math.sin(theta[2]))
        _, hip, knee0, ankle0 = self._refs
        knee = hip + r1 * (knee0 - hip)
        ankle = knee + r2 * (ankle0 - knee0)
        return (0j, hip, knee, ankle), (1 + 0j, r1, r2, r3)

    def body_point(self, pose: Pose, link: int, p0: complex) -> complex:
        """Sigma0 position (complex) of the body-fixed point at p0 (complex, Sigma0) when theta = 0."""
        return pose[0][link] + pose[1][link] * (p0 - self._refs[link])

    def link_com_positions(self, q: tuple[float, ...]) -> list[Point]:
        """World (x, z) of each link's centre of mass at one state: where an engine puts its bodies."""
        return [self.world_point(q, k, link.com) for k, link in enumerate(self.links)]

    def crouch_pose(self) -> tuple[float, float, float, float, float, float]:
        """q of the crouch, standing with the foot flat on the ground (z = 0) and the heel at x = 0.

        The foot axis points along -Y of its frame, so it is horizontal and forward when
        psi + theta1 + theta2 + theta3 = pi/2."""
        theta = self.crouch
        psi = math.pi / 2 - sum(theta)
        heel = self.world_point((0.0, 0.0, psi, *theta), 3, self.heel)
        return (-heel[0], -heel[1], psi, *theta)

    def crouch_problem(self) -> str | None:
        """Why the crouch cannot be simulated, or None: a link other than the foot in the ground when the
        foot stands flat (e.g. the thickness in front of the ankle line drops the ankle, and with it the
        shank's 20 mm box, onto the ground: `robot.foot_side`)."""
        z = self.corners(self.place(np.array([self.crouch_pose()])))[0].imag[0]
        for k, name in enumerate(LINKS[:3]):
            low = z[self._corner_link == k].min()
            if low < 0:
                return (f"robot.crouch_deg / robot.foot_side: with the foot flat on the ground in the crouch the "
                        f"{name}'s box lies {-low / MM:.2f} mm in it")
        return None

    def world_point(self, q: tuple[float, ...], link: int, p: Point) -> Point:
        """World (x, z) of the body point p (Sigma0 at theta = 0) of `link` at one state, in real arithmetic:
        engines place their bodies with it and every run starts from the state it gives (the crouch), so
        its rounding is that of every earlier run's outcome table (tests hold it to `points`)."""
        origin, angle = (0.0, 0.0), 0.0
        for i in range(link):  # frame i + 1 sits at joint i, turned by theta_1 + ... + theta_(i+1)
            if i:
                j0, j1 = self.joints[i - 1], self.joints[i]
                d = _rotate((j1[0] - j0[0], j1[1] - j0[1]), angle)
                origin = (origin[0] + d[0], origin[1] + d[1])
            else:
                origin = self.joints[0]
            angle += q[3 + i]
        ref = (0.0, 0.0) if link == 0 else self.joints[link - 1]
        d = _rotate((p[0] - ref[0], p[1] - ref[1]), angle)
        sigma0 = (origin[0] + d[0], origin[1] + d[1])
        trunk_com = self.links[0].com
        d = _rotate((sigma0[0] - trunk_com[0], sigma0[1] - trunk_com[1]), q[2])
        return (q[0] + d[0], q[1] + d[1])

    def paper_means(self) -> dict[int, tuple[float, float, float, float]]:
        """Table 2's means [mm] at the same place on this robot's links (`paper.cluster_means_on`)."""
        (_, hip), (_, knee), _ = self.joints
        return paper.cluster_means_on(round(hip / MM, 9), round(knee / MM, 9))

    def paper_toe(self, theta: tuple[float, float, float]) -> Point:
        """The toe of Section 4: on the foot's axis, l4 from the ankle (the paper's x, y)."""
        l1, l2, l3, l4 = self.lengths
        a1, a2, a3 = theta[0], theta[0] + theta[1], theta[0] + theta[1] + theta[2]
        return (
            l2 * math.sin(a1) + l3 * math.sin(a2) + l4 * math.sin(a3),
            -l1 - l2 * math.cos(a1) - l3 * math.cos(a2) - l4 * math.cos(a3),
        )


def _vec(values: list[float] | tuple[float, ...]) -> Point:
    return (float(values[0]) * MM, float(values[1]) * MM)


def build_robot(cfg: RobotConfig, fall_links: Sequence[str] = FALL_PARTS) -> Robot:
    """Convert the Table 1 configuration (mm, g, deg) into the SI model; `fall_links` (outcome.fall_links)
    names the parts whose ground contact is a fall."""
    l1, l2, l3 = cfg.trunk.height * MM, cfg.thigh.height * MM, cfg.shank.height * MM
    ankle_mm = cfg.joints_mm()[2]
    l4, foot_thickness = cfg.foot.width * MM, cfg.foot.height * MM
    hip, knee, ankle = (0.0, -l1), (0.0, -l1 - l2), (0.0, -l1 - l2 - l3)

    def box_link(name: str, top: Point, length: float, width: float, box: object) -> Link:
        centre = (top[0], top[1] - length / 2)
        mass = box.mass * 1e-3
        return Link(name, mass, _box_inertia(mass, width, length), centre, ((centre, width, length),),
                    box.depth * MM)

    trunk_box = box_link("trunk", (0.0, 0.0), l1, cfg.trunk.width * MM, cfg.trunk)
    act = cfg.actuator
    act_mass, act_centre = act.mass * 1e-3, _vec(cfg.actuator_center)
    mass = trunk_box.mass + act_mass
    com = (
        (trunk_box.mass * trunk_box.com[0] + act_mass * act_centre[0]) / mass,
        (trunk_box.mass * trunk_box.com[1] + act_mass * act_centre[1]) / mass,
    )

    def parallel(m: float, inertia: float, c: Point) -> float:
        return inertia + m * ((c[0] - com[0]) ** 2 + (c[1] - com[1]) ** 2)

    trunk = Link(
        "trunk",
        mass,
        parallel(trunk_box.mass, trunk_box.inertia, trunk_box.com)
        + parallel(act_mass, _box_inertia(act_mass, act.width * MM, act.height * MM), act_centre),
        com,
        (trunk_box.boxes[0], (act_centre, act.width * MM, act.height * MM)),
        cfg.trunk.depth * MM,
    )
    thigh = box_link("thigh", hip, l2, cfg.thigh.width * MM, cfg.thigh)
    shank = box_link("shank", knee, l3, cfg.shank.width * MM, cfg.shank)
    # the foot box: across the ankle line on the side foot_side, reaching foot_behind_ankle behind the ankle;
    # its ground-side face (-X) holds heel and toe (at the defaults -1 and 0 these are the same floats as the
    # plain ankle[0] - thickness / 2 etc.: x * 2 / 2 and a + 0.0 are exact)
    side, behind = float(cfg.foot_side), cfg.foot_behind_ankle * MM
    foot_centre = (ankle[0] + side * foot_thickness / 2, ankle[1] + behind - l4 / 2)
    sole = ankle[0] + (side - 1.0) * foot_thickness / 2
    foot_mass = cfg.foot.mass * 1e-3
    foot = Link("foot", foot_mass, _box_inertia(foot_mass, foot_thickness, l4), foot_centre,
                ((foot_centre, foot_thickness, l4),), cfg.foot.depth * MM)
    rad = math.radians
    return Robot(
        links=(trunk, thigh, shank, foot),
        joints=(hip, knee, ankle),
        lengths=(l1, l2, l3, l4),
        p0a=_vec(cfg.p0a),
        p3a=_vec([ankle_mm[0] + cfg.p3a[0], ankle_mm[1] + cfg.p3a[1]]),  # from the ankle; mm first, so the
        # paper's robot has the floats it always had
        heel=(sole, ankle[1] + behind),
        toe=(sole, ankle[1] + behind - l4),
        crouch=tuple(rad(a) for a in cfg.crouch_deg),
        stop_lower=tuple(rad(a) for a in cfg.stop_lower_deg),
        stop_upper=tuple(rad(a) for a in cfg.stop_upper_deg),
        kp=float(cfg.kp),
        kd=float(cfg.kd),
        kp_flight=float(cfg.kp if cfg.kp_flight is None else cfg.kp_flight),
        kd_flight=float(cfg.kd if cfg.kd_flight is None else cfg.kd_flight),
        fall=tuple(any(part in fall_links for part in parts) for parts in PARTS_OF_LINK),
        name=str(cfg.name),
        differs=tuple(paper.differences(cfg)),
    )


def _running_sum(x: np.ndarray) -> np.ndarray:
    """np.cumsum(x, axis=1) of an (n x m) array with few columns, column by column: the same additions
    in the same order (bit-identical), at a fraction of the cost of numpy's scan along so short an axis."""
    out = np.empty_like(x)
    out[:, 0] = x[:, 0]
    for k in range(1, x.shape[1]):
        np.add(out[:, k - 1], x[:, k], out=out[:, k])
    return out


def _row_sum(x: np.ndarray) -> np.ndarray:
    """x.sum(axis=1) of an (n x 4) array: numpy adds such a short contiguous row left to right, so
    this gives the same bits (tests/test_robot.py checks), without the reduction's overhead."""
    return ((x[:, 0] + x[:, 1]) + x[:, 2]) + x[:, 3]


def joint_torque(wire: float | np.ndarray, kp: float, kd: float, target: float | np.ndarray,
                 angle: float | np.ndarray, rate: float | np.ndarray) -> float | np.ndarray:
    """A joint's wire torque plus the PD of Section 3.1 holding it at `target` (the crouch angle): one
    law, evaluated in one order, for the Python loop and the native engine's bookkeeping alike."""
    return wire + kp * (target - angle) - kd * rate
