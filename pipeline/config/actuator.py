"""`actuator` and `tendon`: what pulls the wire, and which joint torques the wire produces."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from pipeline.config.rules import MISSING, at_least, checked, free, greater, optional


class TendonModel(StrEnum):
    """Which joint torques the wire produces (`pipeline.model.tendon`)."""

    wire = "wire"  # -T dL/dtheta: energy-consistent
    eq1 = "eq1"  # the paper's Eq. (1), literally, as relative-joint torques
    eq1_flipped = "eq1_flipped"  # Eq. (1) with its sign flipped, as relative-joint torques
    eq1_per_link = "eq1_per_link"  # Eq. (1) read as per-link (absolute-angle) torques


@dataclass
class ActuatorConfig:
    tension: float = checked(MISSING, at_least(0, " N"))
    stroke_limit: bool = checked(False, free())
    stroke: float = checked(MISSING, greater(0, " mm"))
    bore: float | None = checked(None, optional(greater(0, " mm")))  # a pneumatic cylinder's: supply = T / area
    max_pressure: float | None = checked(None, optional(greater(0, " MPa")))  # its data sheet's working maximum


@dataclass
class TendonConfig:
    model: TendonModel = checked(TendonModel.wire, free())
