"""MuJoCo's own cost per step under each speed lever (issue 15), on the pipeline's kept trajectories.

Every variant is a set of `sim.mujoco` overrides (the adopted levers, one added at a time, starting
from the settings before issue 15) or a tweak of the compiled model (levers tried and rejected).
Each replays the same designs' kept steps bare through `mujoco.rollout` (benchmarks/mujoco_traces.py:
one call per design, no Python per step); variants alternate round by round and the table gives the
median thread CPU time per step, its ratio to "before" within each round (median), and the largest
|q| difference from the pipeline's own states (0 = the same trajectories, bit for bit).

    PYTHONPATH=. .venv/bin/python benchmarks/mujoco_levers.py [n_designs] [rounds]
"""

from __future__ import annotations

import re
import sys

import mujoco
import numpy as np

from benchmarks.mujoco_traces import Replay, collect, mujoco_jumper
from pipeline.sim.engine.mujoco_engine import set_profiler

BEFORE = ["sim.mujoco.ground_pairs=false", "sim.mujoco.disable=[]", "sim.mujoco.profiler=true"]
ADOPTED = {  # cumulative: each row adds one lever to the row above it
    "before (pre issue 15)": BEFORE,
    "+ profiler off": ["sim.mujoco.ground_pairs=false", "sim.mujoco.disable=[]"],
    "+ ground pairs": ["sim.mujoco.disable=[]"],
    "+ no spring, damper": ["sim.mujoco.disable=[spring,damper]"],
    "+ no equality, frictionloss": ["sim.mujoco.disable=[spring,damper,equality,frictionloss]"],
    "+ no island (= defaults)": [],
}
D = mujoco.mjtDisableBit


def _opt(**values):
    def tweak(m):
        for key, value in values.items():
            setattr(m.opt, key, value)
    return tweak


def _disable(flag):
    def tweak(m):
        m.opt.disableflags |= flag
    return tweak


REJECTED = {  # on top of the defaults
    "PGS solver": _opt(solver=mujoco.mjtSolver.mjSOL_PGS),
    "CG solver": _opt(solver=mujoco.mjtSolver.mjSOL_CG),
    "iterations 10": _opt(iterations=10),
    "tolerance 1e-8": _opt(tolerance=1e-8),
    "ls_iterations 5": _opt(ls_iterations=5),
    "elliptic cone": _opt(cone=mujoco.mjtCone.mjCONE_ELLIPTIC),
    "implicitfast": _opt(integrator=mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
    "no midphase, filterparent": _disable(D.mjDSBL_MIDPHASE | D.mjDSBL_FILTERPARENT),
    "no sensors (needs Batch)": _disable(D.mjDSBL_SENSOR),
    "foot pair only": "foot",
    "(no contacts at all)": _disable(D.mjDSBL_CONTACT),
}


def _foot_pair_only(engine) -> None:
    """The engine's model rebuilt with only the ground-foot pair: the same trajectories up to every run's
    stop (the rules see the other links through robot geometry, not MuJoCo contacts), but after a fall
    the links would sink through the ground (sim.early_stop=false runs)."""
    xml = re.sub(r'<pair geom1="ground" geom2="(trunk|thigh|shank)\d+"[^>]*/>', "", engine.xml)
    model = mujoco.MjModel.from_xml_string(xml)
    model.site_sameframe[engine.sites] = 0
    engine.model = engine._models[0] = model


def main(n: int, rounds: int) -> None:
    traces = collect(n)
    replays, profiler = {}, {}
    for name, overrides in ADOPTED.items():
        jumper = mujoco_jumper(*overrides)
        replays[name], profiler[name] = Replay(jumper.engine), jumper.spec.physics.mujoco.profiler
    for name, tweak in REJECTED.items():
        jumper = mujoco_jumper()
        _foot_pair_only(jumper.engine) if tweak == "foot" else tweak(jumper.engine.model)
        replays[name], profiler[name] = Replay(jumper.engine), False
    cost = {name: [] for name in replays}
    err = {}
    for _ in range(rounds):
        for name, replay in replays.items():
            set_profiler(profiler[name])
            seconds, steps, err[name] = replay.run(traces)
            cost[name].append(seconds / steps * 1e6)
    set_profiler(False)
    base = np.array(cost["before (pre issue 15)"])
    print(f"{len(traces)} designs, {steps} kept steps ({steps / len(traces):.0f} per design), {rounds} rounds; "
          f"MuJoCo {mujoco.__version__}")
    print(f"{'variant':30s} {'us/step':>8s} {'vs before':>9s} {'max |dq| vs pipeline':>21s}")
    for name, values in cost.items():
        if name == next(iter(REJECTED)):
            print("tried on top of the defaults:")
        print(f"{name:30s} {np.median(values):8.2f} {np.median(np.array(values) / base):9.3f} {err[name]:21.1e}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 150, int(sys.argv[2]) if len(sys.argv) > 2 else 7)
