"""`robot`: the links of Table 1, where the wire is attached on them, the crouch, the joint stops and the
PD gains, in the paper's units (mm, g, degrees); `pipeline.model.robot.build_robot` converts them to SI.
Every attachment is given on its own link, so changing a length moves what sits on that link."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.config.rules import (
    MISSING,
    at_least,
    between,
    checked,
    finite,
    greater,
    interval,
    items,
    optional,
    require,
    text,
)


@dataclass
class BoxConfig:
    """A link of Table 1: `width` x `depth` x `height` [mm] and `mass` [g]."""

    width: float = checked(MISSING, greater(0, " mm"))
    depth: float = checked(MISSING, greater(0, " mm"))
    height: float = checked(MISSING, greater(0, " mm"))
    mass: float = checked(MISSING, greater(0, " g"))


POINT = items(finite(), length=2, what="coordinates [x, y] in mm")
ANGLES = items(finite(), length=3, what="joint angles (hip, knee, ankle) in degrees")


@dataclass
class PulleyRegion:
    """Where a pulley may sit [mm], relative to its link's proximal joint at theta = 0: x across the leg
    (forward +), y along it (towards the trunk +)."""

    x: list[float] = checked(MISSING, interval())
    y: list[float] = checked(MISSING, interval())


def outside(point: tuple[float, float], box: tuple[float, float, float, float]) -> float:
    """How far [mm] a point lies outside a box (x_lo, x_hi, y_lo, y_hi), the larger of the two axes."""
    x, y = point
    return max(box[0] - x, x - box[1], box[2] - y, y - box[3], 0.0)


@dataclass
class RobotConfig:
    name: str = checked("paper", text())  # which robot, for reports and recordings
    trunk: BoxConfig = field(default_factory=BoxConfig)
    thigh: BoxConfig = field(default_factory=BoxConfig)
    shank: BoxConfig = field(default_factory=BoxConfig)
    foot: BoxConfig = field(default_factory=BoxConfig)
    actuator: BoxConfig = field(default_factory=BoxConfig)
    actuator_center: list[float] = checked(MISSING, POINT)  # [mm] on the trunk (Sigma0, the trunk's frame)
    p0a: list[float] = checked(MISSING, POINT)  # [mm] the wire's origin on the actuator, Sigma0
    p3a: list[float] = checked(MISSING, POINT)  # [mm] the wire's end on the foot, relative to the ankle (theta = 0)
    thigh_pulley: PulleyRegion = field(default_factory=PulleyRegion)  # where P1a may sit, from the hip
    shank_pulley: PulleyRegion = field(default_factory=PulleyRegion)  # where P2a may sit, from the knee
    lever: float = checked(MISSING, at_least(0, " mm"))  # how far an attachment may sit outside its link's box
    foot_behind_ankle: float = checked(0.0, at_least(0, " mm"))  # how far the foot box reaches behind the ankle
    foot_side: float = checked(-1.0, between(-1, 1))  # thickness across the ankle line: -1 behind, +1 in front
    crouch_deg: list[float] = checked(MISSING, ANGLES)  # theta1..3 before lift-off
    stop_lower_deg: list[float] = checked(MISSING, ANGLES)
    stop_upper_deg: list[float] = checked(MISSING, ANGLES)
    kp: float = checked(MISSING, at_least(0, " Nm/rad"))
    kd: float = checked(MISSING, at_least(0, " Nm/(rad/s)"))
    # the PD after lift-off, a builder's landing controller (null: kp and kd throughout, as the paper)
    kp_flight: float | None = checked(None, optional(at_least(0, " Nm/rad")))
    kd_flight: float | None = checked(None, optional(at_least(0, " Nm/(rad/s)")))

    def link_boxes(self) -> dict[str, tuple[float, float, float, float]]:
        """Each link's box (x_lo, x_hi, y_lo, y_hi) [mm] at theta = 0 in the frame its attachments are given
        in: the trunk and actuator in Sigma0, thigh and shank from their proximal joint, the foot from the
        ankle."""
        act = self.actuator
        cx, cy = self.actuator_center
        side, t = self.foot_side, self.foot.height
        return {"trunk": (-self.trunk.width / 2, self.trunk.width / 2, -self.trunk.height, 0.0),
                "actuator": (cx - act.width / 2, cx + act.width / 2, cy - act.height / 2, cy + act.height / 2),
                "thigh": (-self.thigh.width / 2, self.thigh.width / 2, -self.thigh.height, 0.0),
                "shank": (-self.shank.width / 2, self.shank.width / 2, -self.shank.height, 0.0),
                "foot": ((side - 1) * t / 2, (side + 1) * t / 2, self.foot_behind_ankle - self.foot.width,
                         self.foot_behind_ankle)}

    def joints_mm(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """Hip, knee and ankle in Sigma0 at theta = 0 [mm]."""
        hip = -self.trunk.height
        knee = hip - self.thigh.height
        return (0.0, hip), (0.0, knee), (0.0, knee - self.shank.height)

    def validate(self, prefix: str) -> None:
        behind, width = f"{prefix}foot_behind_ankle", f"{prefix}foot.width"
        require(self.foot_behind_ankle < self.foot.width, behind, self.foot_behind_ankle,
                f"must be below {width}={self.foot.width:g} mm",
                also=[(width, self.foot.width, f"must be above {behind}={self.foot_behind_ankle:g} mm")])
        boxes = self.link_boxes()
        off = min(outside(tuple(self.p0a), boxes["trunk"]), outside(tuple(self.p0a), boxes["actuator"]))
        require(off <= self.lever, f"{prefix}p0a", self.p0a, f"lies {off:g} mm off the trunk and the actuator, "
                f"beyond {prefix}lever={self.lever:g} mm")
        off = outside(tuple(self.p3a), boxes["foot"])
        require(off <= self.lever, f"{prefix}p3a", self.p3a, f"lies {off:g} mm off the foot (from the ankle), "
                f"beyond {prefix}lever={self.lever:g} mm")
        for key, link, joint in (("thigh_pulley", "thigh", "hip"), ("shank_pulley", "shank", "knee")):
            region: PulleyRegion = getattr(self, key)
            lo, hi = region.y
            require(lo >= 0 or hi <= 0, f"{prefix}{key}.y", region.y, f"crosses the {joint}: give it on one side of "
                    "the joint (y >= 0 towards the trunk, or y <= 0 along the link)")
            corners = [(x, y) for x in region.x for y in region.y]
            off = max(outside(c, boxes[link]) for c in corners)
            require(off <= self.lever, f"{prefix}{key}", [list(region.x), list(region.y)],
                    f"reaches {off:g} mm off the {link}, beyond {prefix}lever={self.lever:g} mm")
        for i in range(3):
            lo, hi, q0 = self.stop_lower_deg[i], self.stop_upper_deg[i], self.crouch_deg[i]
            lower, upper, crouch = (f"{prefix}{name}[{i}]" for name in ("stop_lower_deg", "stop_upper_deg",
                                                                         "crouch_deg"))
            require(lo < hi, lower, lo, f"must be below {upper}={hi:g}",
                    also=[(upper, hi, f"must be above {lower}={lo:g}")])
            require(lo <= q0 <= hi, crouch, q0, f"must lie within the stops [{lo:g}, {hi:g}]",
                    also=[(lower, lo, f"must be <= {crouch}={q0:g}: the crouch lies within the stops"),
                          (upper, hi, f"must be >= {crouch}={q0:g}: the crouch lies within the stops")])
