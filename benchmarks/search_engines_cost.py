"""The search across engines against today's MuJoCo-only search, per trial, in one run: the same sampler seed,
robust group and rungs; `optimize.engines` adds the other engines (the same members) for the trials that reach
`optimize.engine_rung`, `optimize.paired` the paired test. Prints CPU and wall time per trial, the member runs
per engine and the best trial's value (the worst engine's p_low for the search across engines).

    PYTHONPATH=. .venv/bin/python benchmarks/search_engines_cost.py [trials] [engines] [overrides...]
    e.g. benchmarks/search_engines_cost.py 32 pybullet robust=builder executor.n_jobs=1
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import optuna

from pipeline.cli import check, engine_sim
from pipeline.config import register_schemas
from pipeline.studies.optimize import search as opt


def measure(overrides: list[str], engines: list[str], out: Path) -> dict:
    register_schemas()
    cfg = check("optimize", overrides, writes_run_dir=False)
    sims = {e: engine_sim(e) for e in engines}
    runs = {"mujoco": 0, **dict.fromkeys(engines, 0)}
    original = opt.run_ensembles

    def counted(c, work, rc):
        for spec, start, stop in work:
            runs[str(spec.physics.engine)] += stop - start
        return original(c, work, rc)

    opt.run_ensembles = counted
    try:
        wall, cpu = time.perf_counter(), time.process_time()
        study = opt.search(cfg, out, log=lambda _: None, engine_sims=sims)[0]
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    finally:
        opt.run_ensembles = original
    trials = len(opt.finished(study))
    best = opt.top_trials(study, 1)
    return {"trials": trials, "wall_s_per_trial": wall / trials, "cpu_s_per_trial": cpu / trials, "runs": runs,
            "best": None if not best else (best[0].number, best[0].value, best[0].user_attrs.get("p_low_by_engine"))}


def main(trials: int, engines: list[str], extra: list[str]) -> None:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    base = [f"optimize.trials={trials}", *extra]
    with tempfile.TemporaryDirectory() as tmp:
        alone = measure(base, [], Path(tmp) / "alone")
        every = measure([*base, f"optimize.engines=[{','.join(engines)}]", "optimize.paired=true"], engines,
                        Path(tmp) / "every")
    for name, r in (("MuJoCo only", alone), (f"+ {', '.join(engines)}, paired", every)):
        print(f"{name:28} {r['trials']} trials, {r['wall_s_per_trial']:.2f} s wall and {r['cpu_s_per_trial']:.2f} s "
              f"CPU (this process) per trial, member runs {r['runs']}, best (trial, value, p_low by engine) "
              f"{r['best']}")
    print(f"per trial, wall: {every['wall_s_per_trial'] / alone['wall_s_per_trial']:.2f}x the MuJoCo-only search")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 32, (sys.argv[2] if len(sys.argv) > 2 else "pybullet").split(","),
         sys.argv[3:])
