"""The native MuJoCo loop of two (or more) versions of the code, in one process, round by round.

Each version is a git revision (or `.` for the working tree) whose `pipeline` package and `conf/` are
extracted to a temporary folder and imported under its own module objects: `sys.modules` is switched
to a version's modules while it runs, so both versions' jumpers live side by side and machine load hits
them alike. Per round every version runs the same designs (`run_many` in groups of --group, process
CPU time); printed: median CPU time per design of each, the median ratio to the first version within
a round, and whether every outcome row equals the first version's, field by field (bit for bit).

    PYTHONPATH=. .venv/bin/python benchmarks/native_ab.py REV_A REV_B [...] [--n N] [--rounds R] [-- overrides]
    e.g. ... native_ab.py main . --n 300 --rounds 7
"""

from __future__ import annotations

import argparse
import importlib
import math
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

GROUP = 100
MODULES = ("pipeline.cli", "pipeline.config", "pipeline.sim.jumper", "pipeline.sim.engine.mujoco_engine")


def _own(name: str) -> bool:
    return name == "pipeline" or name.startswith("pipeline.")


class Version:
    """One revision's pipeline, imported on its own, with a Jumper of the native MuJoCo loop."""

    def __init__(self, rev: str, folder: Path, overrides: list[str]):
        self.rev = rev
        if rev == ".":
            root = Path(__file__).resolve().parent.parent
        else:
            root = folder / rev.replace("/", "_")
            root.mkdir()
            archive = subprocess.run(["git", "archive", rev, "pipeline", "conf"], check=True,
                                     capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", str(root)], input=archive, check=True)
        for name in [n for n in sys.modules if _own(n)]:
            del sys.modules[name]
        sys.path.insert(0, str(root))
        try:
            cli, config, jumper, mujoco_engine = (importlib.import_module(m) for m in MODULES)
            from omegaconf import OmegaConf

            cfg = OmegaConf.to_object(cli.compose_config("jump", ["sim=mujoco", *overrides]))
            self.jumper = jumper.Jumper(cfg)
            self.jumper.engine  # noqa: B018 (builds the engine now, while this version's modules are loaded)
            self.design = config.DesignConfig
            self.set_profiler = mujoco_engine.set_profiler
            self.profiler = self.jumper.spec.physics.mujoco.profiler
        finally:
            sys.path.remove(str(root))
        self.modules = {n: m for n, m in sys.modules.items() if _own(n)}

    def run(self, designs: list[tuple], group: int = GROUP) -> tuple[float, list[dict]]:
        """(CPU seconds, outcome rows) of the designs, `group` designs per `run_many` call."""
        for name in [n for n in sys.modules if _own(n)]:
            del sys.modules[name]
        sys.modules.update(self.modules)
        self.set_profiler(self.profiler)
        specs = [self.design(*d) for d in designs]
        cost, rows = 0.0, []
        for first in range(0, len(specs), group):
            t = time.process_time()
            results = self.jumper.run_many(specs[first:first + group])
            cost += time.process_time() - t
            rows += [o.as_row() for o, _ in results]
        return cost, rows


def designs(n: int, seed: int) -> list[tuple]:
    """The designs of tests.test_jump.grid_sample (the paper's 1.5 mm grid), as plain tuples."""
    rng = random.Random(seed)
    axis = [i * 1.5 for i in range(21)]
    return [(rng.choice(axis), -125 + rng.choice(axis), -15 + rng.choice(axis), -238.75 + rng.choice(axis))
            for _ in range(n)]


def _same(a: dict, b: dict) -> bool:
    def eq(x, y) -> bool:
        return x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))
    return a.keys() == b.keys() and all(eq(a[k], b[k]) for k in a)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("revs", nargs="+")
    parser.add_argument("--n", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--seed", type=int, default=99)
    parser.add_argument("--group", type=int, default=GROUP, help="designs per run_many call (a sweep's chunk)")
    args, overrides = parser.parse_known_args()
    overrides = [o for o in overrides if o != "--"]
    work = designs(args.n, args.seed)
    with tempfile.TemporaryDirectory() as folder:
        versions = [Version(rev, Path(folder), overrides) for rev in args.revs]
        for v in versions:  # warm up (first-call costs) and the reference rows
            v.run(work[:GROUP])
        cost = {v.rev: [] for v in versions}
        identical = dict.fromkeys(cost, True)
        for r in range(args.rounds):
            order = versions if r % 2 == 0 else versions[::-1]
            rows = {}
            for v in order:
                c, rows[v.rev] = v.run(work, args.group)
                cost[v.rev].append(c / args.n)
            base = rows[versions[0].rev]
            for v in versions[1:]:
                identical[v.rev] &= all(_same(a, b) for a, b in zip(base, rows[v.rev], strict=True))
    first = np.array(cost[versions[0].rev])
    print(f"{args.n} designs (seed {args.seed}), {args.rounds} rounds, groups of {args.group}; "
          f"overrides: {' '.join(overrides) or 'none'}")
    for v in versions:
        c = np.array(cost[v.rev])
        print(f"{v.rev:>12s}  {np.median(c) * 1e3:6.3f} ms/design  vs {versions[0].rev}: {np.median(c / first):.3f}"
              f"  rows identical: {identical[v.rev]}")


if __name__ == "__main__":
    main()
