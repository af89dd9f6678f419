"""`procedure`: Section 4 run forwards (`python -m pipeline.design`): the designs whose toe force is vertical
for given K, as candidates to simulate beside the grid's best."""

from __future__ import annotations

from dataclasses import dataclass

from pipeline.config.rules import at_least, checked, free, greater, items, one_of


@dataclass
class ProcedureConfig:
    # K = -Fy/T to design for; empty: the values that fit the region
    k: list[float] = checked(None, items(greater(0), distinct=True, what="values of K"), factory=list)
    crouch: str = checked("both", one_of(("paper", "over_toe", "both")))  # the robot's, one over the toe, or both
    region: str = checked("reach", one_of(("reach", "pulleys")))  # where pulleys may go: the links' reach or
    # the robot's pulley regions
    candidates: int = checked(6, at_least(1))  # designs per crouch and K, evenly along the locus
    auto_ks: int = checked(5, at_least(1))  # K values tried when `k` is empty
    compare_grid: bool = checked(True, free())  # also run the study on `grid`: the grid's best beside them
    samples: int = checked(2001, at_least(2))  # points along each ray of P2a
