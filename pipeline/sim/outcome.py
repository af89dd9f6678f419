"""What one simulated jump produced: the row the sweep's outcome table holds per design."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

# Outcome categories, in the order they are decided (the first that applies wins).
DEGENERATE = "degenerate_geometry"  # no well-defined wire torque; not simulated
UNSTABLE = "unstable"  # numerical blow-up (NaN, absurd speed, deep penetration)
NO_LIFTOFF = "no_liftoff"  # the foot never left the ground before a fall or the timeout
TOO_LOW = "too_low"  # lifted off, jump height <= threshold
FELL = "fell"  # high enough, but trunk, thigh or shank touched the ground
UNFINISHED = "unfinished"  # high enough, but still in the air at max_time
SUCCESS = "success"  # lift-off, height > threshold, landed on the foot and did not fall
ENGINE_CRASH = "engine_crash"  # the design crashed its worker process twice (set by the runner, not simulated)
CATEGORIES = (DEGENERATE, UNSTABLE, NO_LIFTOFF, TOO_LOW, FELL, UNFINISHED, SUCCESS, ENGINE_CRASH)


@dataclass
class Outcome:
    category: str
    stop_reason: str
    lifted_off: bool
    t_liftoff: float  # [s], NaN without lift-off
    max_heel: float  # [mm] highest heel point above the ground
    max_toe: float  # [mm]
    height: float  # [mm] min(max_heel, max_toe), Section 3.1
    max_com: float  # [mm] highest CoM
    touched_down: bool
    t_touchdown: float  # [s]
    fell: bool
    landed_upright: bool  # touched down on the foot and did not fall (False if not observed)
    t_end: float  # [s] simulated time when the run stopped
    steps: int
    wire_travel: float  # [mm] wire shortening from the crouch to lift-off (or to the end)
    wire_work: float  # [J] T x wire shortening, the energy the wire can deliver
    tendon_work: float  # [J] work done by the applied tendon torques, sum of tau . dtheta
    energy_gain: float  # [J] kinetic + gravitational energy gained from the start to lift-off
    spring_energy: float  # [J] energy stored in the PD springs of Section 3.1 at lift-off
    energy_excess: float  # [J] energy_gain + spring_energy - wire_work: > 0 is numerical error (tendon=wire)

    @property
    def success(self) -> bool:
        return self.category == SUCCESS

    def as_row(self) -> dict:
        return asdict(self)

    @classmethod
    def columns(cls) -> list[str]:
        return [f.name for f in fields(cls)]

    def differences(self, row: Mapping[str, object]) -> dict[str, tuple[object, object]]:
        """{field: (row's value, this outcome's)} for every field that differs from a table row (exactly;
        NaN equals NaN; a field missing from the row differs too): a replay must reproduce its row."""
        diff = {}
        for name, value in self.as_row().items():
            expected = _plain(row[name]) if name in row else "<missing>"
            if not _same(expected, value):
                diff[name] = (expected, value)
        return diff

    @classmethod
    def not_simulated(cls, category: str, reason: str) -> Outcome:
        nan = math.nan
        return cls(category, reason, False, nan, nan, nan, nan, nan, False, nan, False, False, 0.0, 0,
                   nan, nan, nan, nan, nan, nan)


def _plain(value: object) -> object:
    return value.item() if hasattr(value, "item") else value


def _same(a: object, b: object) -> bool:
    both_nan = isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)
    return both_nan or bool(a == b)


# What each category means, in words (`pipeline.sim.describe`); why a run ended is its rule's (pipeline.sim.rules).
MEANINGS = {
    DEGENERATE: "not simulated: the wire has no well-defined torque",
    UNSTABLE: "the simulation blew up (NaN, an absurd speed or a deep penetration)",
    NO_LIFTOFF: "the foot never left the ground",
    TOO_LOW: "lifted off, but the jump is not above the threshold",
    FELL: "high enough, but a link other than the foot touched the ground",
    UNFINISHED: "high enough, but still in the air at sim.max_time",
    SUCCESS: "lifted off above the threshold and landed on its foot without falling",
    ENGINE_CRASH: "not simulated: the design crashed its worker process twice",
}
