"""`robot`: the links of Table 1, the wire's fixed ends, the crouch, the joint stops and the PD gains,
in the paper's units (mm, g, degrees); `pipeline.model.robot.build_robot` converts them to SI."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.config.rules import MISSING, at_least, between, checked, finite, greater, items, require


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
class RobotConfig:
    trunk: BoxConfig = field(default_factory=BoxConfig)
    thigh: BoxConfig = field(default_factory=BoxConfig)
    shank: BoxConfig = field(default_factory=BoxConfig)
    foot: BoxConfig = field(default_factory=BoxConfig)
    actuator: BoxConfig = field(default_factory=BoxConfig)
    actuator_center: list[float] = checked(MISSING, POINT)  # [mm] Sigma0
    p0a: list[float] = checked(MISSING, POINT)  # [mm] the wire's origin on the actuator, Sigma0
    p3a: list[float] = checked(MISSING, POINT)  # [mm] the wire's end on the foot, Sigma0 at theta = 0
    foot_behind_ankle: float = checked(0.0, at_least(0, " mm"))  # how far the foot box reaches behind the ankle
    foot_side: float = checked(-1.0, between(-1, 1))  # thickness across the ankle line: -1 behind, +1 in front
    crouch_deg: list[float] = checked(MISSING, ANGLES)  # theta1..3 before lift-off
    stop_lower_deg: list[float] = checked(MISSING, ANGLES)
    stop_upper_deg: list[float] = checked(MISSING, ANGLES)
    kp: float = checked(MISSING, at_least(0, " Nm/rad"))
    kd: float = checked(MISSING, at_least(0, " Nm/(rad/s)"))

    def validate(self, prefix: str) -> None:
        behind, width = f"{prefix}foot_behind_ankle", f"{prefix}foot.width"
        require(self.foot_behind_ankle < self.foot.width, behind, self.foot_behind_ankle,
                f"must be below {width}={self.foot.width:g} mm",
                also=[(width, self.foot.width, f"must be above {behind}={self.foot_behind_ankle:g} mm")])
        for i in range(3):
            lo, hi, q0 = self.stop_lower_deg[i], self.stop_upper_deg[i], self.crouch_deg[i]
            lower, upper, crouch = (f"{prefix}{name}[{i}]" for name in ("stop_lower_deg", "stop_upper_deg",
                                                                         "crouch_deg"))
            require(lo < hi, lower, lo, f"must be below {upper}={hi:g}",
                    also=[(upper, hi, f"must be above {lower}={lo:g}")])
            require(lo <= q0 <= hi, crouch, q0, f"must lie within the stops [{lo:g}, {hi:g}]",
                    also=[(lower, lo, f"must be <= {crouch}={q0:g}: the crouch lies within the stops"),
                          (upper, hi, f"must be >= {crouch}={q0:g}: the crouch lies within the stops")])
