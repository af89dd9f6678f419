"""`design` and `grid`: the four pulley coordinates of one design, and the box of designs a sweep runs.
Designs and grid boxes are in Sigma0 at theta = 0, as the paper's tables. The shipped ones are placed on
their links: a grid takes its box from the robot's pulley regions (`${jw.pulleys:y_h}`) and a design its
heights from its joint (`${jw.hip:22.5}`: 22.5 mm above the hip), so both follow the robot's links."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from omegaconf import OmegaConf

from pipeline.config.rules import MISSING, at_least, checked, finite, greater, interval, require, shown

PARAMETERS = ("x_h", "y_h", "x_k", "y_k")  # [mm] P1a = (x_h, y_h) on the thigh, P2a = (x_k, y_k) on the shank


@dataclass
class DesignConfig:
    """The four swept pulley coordinates [mm], Sigma0 at theta = 0 (Section 3.1)."""

    x_h: float = checked(MISSING, finite())
    y_h: float = checked(MISSING, finite())
    x_k: float = checked(MISSING, finite())
    y_k: float = checked(MISSING, finite())


def pulley_box(axis: str, *, _root_: Any) -> list[float]:
    """The robot's pulley region for design coordinate `axis` (x_h, y_h: thigh; x_k, y_k: shank) in Sigma0
    [mm]: the config resolver `jw.pulleys`."""
    robot = _root_.robot
    hip = -float(robot.trunk.height)
    region, joint = (robot.thigh_pulley, hip) if axis.endswith("_h") else (robot.shank_pulley,
                                                                            hip - float(robot.thigh.height))
    if axis.startswith("x"):
        return [float(v) for v in region.x]
    return [joint + float(v) for v in region.y]


def above_joint(joint: str, offset: float, *, _root_: Any) -> float:
    """Sigma0's y [mm] of a point `offset` mm above the robot's hip or knee at theta = 0 (towards the trunk):
    the config resolvers `jw.hip` and `jw.knee`."""
    robot = _root_.robot
    hip = -float(robot.trunk.height)
    return (hip if joint == "hip" else hip - float(robot.thigh.height)) + float(offset)


def pulley_middle(axis: str, *, _root_: Any) -> float:
    """The middle of the robot's pulley region for a design coordinate (`design=middle`): `jw.middle`."""
    return sum(pulley_box(axis, _root_=_root_)) / 2


# registered on import: every config that names them (a grid, a run directory's saved config) resolves them
OmegaConf.register_new_resolver("jw.pulleys", pulley_box, replace=True)
OmegaConf.register_new_resolver("jw.middle", pulley_middle, replace=True)
OmegaConf.register_new_resolver("jw.hip", lambda offset, _root_: above_joint("hip", offset, _root_=_root_),
                                replace=True)
OmegaConf.register_new_resolver("jw.knee", lambda offset, _root_: above_joint("knee", offset, _root_=_root_),
                                replace=True)


def axis_length(bounds: list[float], step: float) -> int:
    """How many grid values lo, lo + step, ... <= hi an axis holds (tolerant of 1.5 mm round-off)."""
    return int(math.floor((float(bounds[1]) - float(bounds[0])) / step + 1e-9)) + 1


@dataclass
class GridConfig:
    """The swept box [mm] (Section 3.1) and its step; every axis runs lo, lo + step, ..., hi."""

    x_h: list[float] = checked(MISSING, interval())
    y_h: list[float] = checked(MISSING, interval())
    x_k: list[float] = checked(MISSING, interval())
    y_k: list[float] = checked(MISSING, interval())
    step: float = checked(MISSING, greater(0, " mm"))
    max_designs: int = checked(5_000_000, at_least(1))  # refuse grids larger than this before starting

    def validate(self, prefix: str) -> None:
        self.check_step(self.step, f"{prefix}step", prefix)

    def designs(self, step: float | None = None) -> int:
        """How many designs the box holds at `step` (default: its own)."""
        return math.prod(axis_length(getattr(self, axis), step or self.step) for axis in PARAMETERS)

    def check_step(self, step: float, step_key: str, prefix: str) -> None:
        """The box at `step` (`step_key` names it): every axis ends on the grid, and no more designs than
        max_designs; each rule worded for every key it involves."""
        for axis in PARAMETERS:
            bounds = [float(b) for b in getattr(self, axis)]
            lo, hi = bounds
            last = lo + (axis_length(bounds, step) - 1) * step
            fix = f"the last value would be {last:g}): make hi - lo a multiple of the step"
            require(abs(last - hi) <= 1e-6 * max(1.0, abs(hi)), f"{prefix}{axis}", bounds,
                    f"{hi:g} is not on the grid {lo:g} + k x {step_key}={step:g} ({fix}",
                    also=[(step_key, step, f"leaves {hi:g} of {prefix}{axis}={shown(bounds)} off the grid ({fix}")])
        n = self.designs(step)
        too_many = f"gives {n:,} designs, more than {prefix}max_designs={self.max_designs:,}"
        require(n <= self.max_designs, step_key, step, too_many,
                also=[(f"{prefix}max_designs", self.max_designs, f"is below the {n:,} designs of {step_key}={step:g}"),
                      *((f"{prefix}{axis}", [float(b) for b in getattr(self, axis)], f"with {step_key}={step:g} "
                         f"{too_many}") for axis in PARAMETERS)])
