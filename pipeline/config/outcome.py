"""`outcome`: what counts as lift-off, landing, a fall and a numerical blow-up."""

from __future__ import annotations

from dataclasses import dataclass

from pipeline.config.rules import MISSING, at_least, checked, greater, items, one_of, require

FALL_PARTS = ("trunk", "actuator", "thigh", "shank")  # what `outcome.fall_links` may name


@dataclass
class OutcomeConfig:
    height_threshold: float = checked(MISSING, at_least(0, " mm"))
    contact_distance: float = checked(MISSING, at_least(0, " mm"))
    liftoff_timeout: float = checked(MISSING, greater(0, " s"))
    settle_speed: float = checked(MISSING, greater(0, " m/s"))
    settle_time: float = checked(MISSING, greater(0, " s"))
    unstable_speed: float = checked(MISSING, greater(0, " m/s"))
    unstable_penetration: float = checked(MISSING, greater(0, " mm"))
    # the links whose ground contact is a fall; the foot's never is
    fall_links: list[str] = checked(None, items(one_of(FALL_PARTS), distinct=True), factory=lambda: list(FALL_PARTS))

    def validate(self, prefix: str) -> None:
        links = list(self.fall_links)
        require(("trunk" in links) == ("actuator" in links), f"{prefix}fall_links", links,
                "must hold trunk and actuator both or neither: they are one rigid body in every engine "
                "(pybullet's contact points do not say which of a link's boxes touched)")
