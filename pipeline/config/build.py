"""`kit`: what `python -m pipeline.build` cuts that the model leaves open (hole sizes, the material kept
around a hole), and the schema of the measured reliabilities a build sheet quotes (conf/measured.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from pipeline.config.rules import MISSING, at_least, checked, greater, items, require, text


@dataclass
class KitConfig:
    joint_hole: float = checked(MISSING, greater(0, " mm"))  # a joint's axle
    pulley_hole: float = checked(MISSING, greater(0, " mm"))  # a pulley's axle (the model's pulley is a point)
    wire_end_hole: float = checked(MISSING, greater(0, " mm"))  # where the wire is tied or leaves the actuator
    edge: float = checked(MISSING, greater(0, " mm"))  # material kept around a hole beyond the link's box


@dataclass
class Count:
    """Successes of a number of runs in one engine."""

    successes: int = checked(MISSING, at_least(0))
    runs: int = checked(MISSING, at_least(1))

    def validate(self, prefix: str) -> None:
        require(self.successes <= self.runs, f"{prefix}successes", self.successes,
                f"must be <= {prefix}runs={self.runs}")


@dataclass
class Measured:
    """One robot's measured p_success: the build config's overrides that compose it (the sheet quotes the
    numbers only for a robot equal to that one) and its ensembles' counts per engine."""

    source: str = checked(MISSING, text())  # where the numbers come from, for the sheet
    overrides: list[str] = checked(None, items(text(), min_length=1), factory=list)
    engines: dict[str, Count] = field(default_factory=dict)


@dataclass
class MeasuredFile:
    records: dict[str, Measured] = field(default_factory=dict)
