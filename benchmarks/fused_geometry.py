"""A lever measured and not adopted (issue 15): the native loop's per-block geometry as one compiled pass.

Per 48-step block of 32 slots the loop places the links (`Robot.place`), finds the corner clearances
(`Robot.ground_clearances`) and derives heights, energies and the unstable test (`Rules.derive`): ~15 numpy
passes. This file writes the same arithmetic as one numba kernel over the states and compares cost and
values with the numpy path on random states near the crouch. It needs numba, which is not a dependency of
the project (`.venv/bin/python -m pip install numba` first; it is not in requirements.lock).

    PYTHONPATH=. .venv/bin/python benchmarks/fused_geometry.py [blocks]
"""

from __future__ import annotations

import math
import sys
import time

import numba
import numpy as np

from pipeline.sim.rules import Rules
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config

SLOTS, BLOCK = 32, 48


@numba.njit(cache=False, nogil=True)
def _geometry(q, qd, trunk_com, to_next, corner_link, corner_off, corner_fall, heel_off, toe_off, com_local,
              masses, inertias, shares, gravity, limits, max_depth, out, unstable):
    """Per state: foot, fall and lowest clearance, heel, toe, CoM height, kinetic, potential (rows of out)."""
    rot_re, rot_im, sh_re, sh_im = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    for i in range(q.shape[0]):
        angle = q[i, 2]
        for k in range(4):
            if k > 0:
                angle = q[i, 2] + q[i, 3] if k == 1 else angle + q[i, 2 + k]
            rot_re[k], rot_im[k] = math.cos(angle), math.sin(angle)
        sh_re[0] = q[i, 0] - (rot_re[0] * trunk_com.real - rot_im[0] * trunk_com.imag)
        sh_im[0] = q[i, 1] - (rot_re[0] * trunk_com.imag + rot_im[0] * trunk_com.real)
        for k in range(1, 4):
            d = to_next[k - 1]
            sh_re[k] = sh_re[k - 1] + rot_re[k - 1] * d.real - rot_im[k - 1] * d.imag
            sh_im[k] = sh_im[k - 1] + rot_re[k - 1] * d.imag + rot_im[k - 1] * d.real
        foot, fall, lowest = np.inf, np.inf, np.inf
        for c in range(corner_link.shape[0]):
            k, o = corner_link[c], corner_off[c]
            z = rot_re[k] * o.imag + rot_im[k] * o.real + sh_im[k]
            if k == 3:
                foot = min(foot, z)
            elif corner_fall[c]:
                fall = min(fall, z)
            lowest = min(lowest, z)
        spin, moment_re, moment_im, kinetic, potential, com = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        for k in range(4):
            o = com_local[k]
            c_re = rot_re[k] * o.real - rot_im[k] * o.imag + sh_re[k]
            c_im = rot_re[k] * o.imag + rot_im[k] * o.real + sh_im[k]
            pivot_re, pivot_im = (c_re, c_im) if k == 0 else (sh_re[k], sh_im[k])
            w = qd[i, 2 + k]
            spin += w
            moment_re += w * pivot_re
            moment_im += w * pivot_im
            vx = qd[i, 0] - (c_im * spin - moment_im)
            vz = qd[i, 1] + (c_re * spin - moment_re)
            kinetic += (vx * vx + vz * vz) * (0.5 * masses[k]) + spin * spin * (0.5 * inertias[k])
            potential += c_im * (gravity * masses[k])
            com += c_im * shares[k]
        out[0, i], out[1, i], out[2, i] = foot, fall, lowest
        out[3, i] = rot_re[3] * heel_off.imag + rot_im[3] * heel_off.real + sh_im[3]
        out[4, i] = rot_re[3] * toe_off.imag + rot_im[3] * toe_off.real + sh_im[3]
        out[5, i], out[6, i], out[7, i] = com, kinetic, potential
        bad = lowest < -max_depth
        for j in range(6):
            if not (math.isfinite(q[i, j]) and math.isfinite(qd[i, j]) and abs(qd[i, j]) <= limits[j]):
                bad = True
        unstable[i] = bad


def main(blocks: int) -> None:
    spec = run_spec(jump_config("sim=mujoco"))
    robot, rules = spec.robot, Rules(spec)
    rng = np.random.default_rng(0)
    n = SLOTS * BLOCK
    q = np.array(robot.crouch_pose()) + rng.normal(0.0, 0.05, (n, 6))
    qd = rng.normal(0.0, 1.0, (n, 6))
    out, unstable = np.empty((8, n)), np.empty(n, dtype=bool)
    args = (q, qd, robot._trunk_com, np.array(robot._links_to_next), robot._corner_link, robot._corner_offsets,
            robot._corner_fall, robot._heel_off, robot._toe_off, robot._com_local, robot._masses, robot._inertias,
            robot._shares, spec.physics.gravity, rules._speed_limits, rules.max_depth, out, unstable)
    t = time.perf_counter()
    _geometry(*args)
    print(f"numba {numba.__version__}: compile {time.perf_counter() - t:.2f} s")

    def numpy_path():
        place = robot.place(q)
        low = robot.ground_clearances(place)
        return low, rules.derive(q, qd, np.maximum(0.0, -low.lowest), place)

    costs = {}
    for name, fn in (("numpy (the loop's code)", numpy_path), ("one numba kernel", lambda: _geometry(*args))):
        t = time.perf_counter()
        for _ in range(blocks):
            fn()
        costs[name] = (time.perf_counter() - t) / blocks
    for name, cost in costs.items():
        print(f"{name:24} {cost * 1e6:7.1f} us per {SLOTS} x {BLOCK}-step block = {cost / n * 1e6:.3f} us per step")
    low, derived = numpy_path()
    reference = (low.foot, low.fall, low.lowest, derived.heel, derived.toe, derived.com, derived.kinetic,
                 derived.potential)
    for name, mine, theirs in zip(("foot", "fall", "lowest", "heel", "toe", "com", "kinetic", "potential"), out,
                                  reference, strict=True):
        print(f"{name:10} max |difference| {np.max(np.abs(mine - theirs)):.1e}, "
              f"bit-identical {np.mean(mine == theirs):.0%} of states")
    print(f"unstable identical: {np.array_equal(unstable, derived.unstable)}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
