"""Physics check for MuJoCo settings: outcome tables of the same designs with MuJoCo's speed settings off
and under the defaults plus any overrides given, compared design by design.

Prints the share of designs with the same category, the jump height difference (median / max, mm;
the tolerance is 1 mm / 3 mm), the lift-off time difference, how many rows are identical in every
field, and how far the joint stops give in each (the largest excursion of hip, knee or ankle past its
range over all recorded states, degrees). Designs: `grid_sample(n, seed=11)` (the paper's 1.5 mm grid).

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_physics_check.py [n_designs] [overrides...]
    e.g. ... mujoco_physics_check.py 400 sim.mujoco.solver_tolerance=1e-8
"""

from __future__ import annotations

import math
import sys

import numpy as np

from benchmarks.mujoco_floor import BEFORE
from pipeline.sim.jumper import Jumper
from tests.conftest import jump_spec
from tests.test_jump import grid_sample


def table(designs, overrides: list[str]) -> tuple[list[dict], float]:
    jumper = Jumper(jump_spec("sim=mujoco", *overrides))
    lo, hi = np.array(jumper.robot.stop_lower), np.array(jumper.robot.stop_upper)
    rows, give = [], 0.0
    for outcome, trajectory in jumper.run_many(designs, record=True):
        rows.append(outcome.as_row())
        if trajectory is not None and trajectory.q:
            theta = np.asarray(trajectory.q)[:, 3:]
            give = max(give, float(np.max(np.maximum(lo - theta, theta - hi))))
    jumper.close()
    return rows, math.degrees(give)


def _same(a, b) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


def main(n: int, overrides: list[str]) -> None:
    designs = grid_sample(n, seed=11)
    old, old_give = table(designs, BEFORE)
    new, new_give = table(designs, overrides)
    same_cat = sum(a["category"] == b["category"] for a, b in zip(old, new, strict=True))
    both = [(a, b) for a, b in zip(old, new, strict=True) if not (math.isnan(a["height"]) or math.isnan(b["height"]))]
    dh = np.array([abs(a["height"] - b["height"]) for a, b in both])
    dt = np.array([abs(a["t_liftoff"] - b["t_liftoff"]) for a, b in both if a["lifted_off"] and b["lifted_off"]])
    identical = sum(all(_same(a[k], b[k]) for k in a) for a, b in zip(old, new, strict=True))
    print(f"{n} designs (grid_sample seed 11); before: {' '.join(BEFORE)}")
    print(f"after: defaults {' '.join(overrides)}")
    print(f"same category        {same_cat}/{n}")
    print(f"|height difference|  median {np.median(dh):.3g} mm, max {dh.max():.3g} mm  (tolerance 1 / 3 mm)")
    print(f"|lift-off time diff| median {np.median(dt) * 1e3:.3g} ms, max {dt.max() * 1e3:.3g} ms")
    print(f"rows identical in every field {identical}/{n}")
    print(f"largest joint-stop excursion: before {old_give:.3f} deg, after {new_give:.3f} deg")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args.pop(0)) if args and args[0].isdigit() else 400, args)
