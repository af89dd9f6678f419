"""Drake as the held-out judge, beside the other engines: the paper's four cluster means (nominal, each
engine with its own conf/sim settings, at 1 and 0.25 ms), and a robot on the members a search's winner is
checked on (optimize.final_runs members of Sobol seed optimize.final_seed, the robust group's factors),
p_success with its Wilson interval and the failure modes: the shipped winner (+optimized=best) or the
search's start (the paper's robot with the paper grid's most reliable design in MuJoCo, design=best_robust).

    .venv/bin/python benchmarks/drake_judge.py means
    .venv/bin/python benchmarks/drake_judge.py winner|start [engine ...]    (default: drake)
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

from omegaconf import OmegaConf

from pipeline.cli import compose_config, engine_sim, engine_specs
from pipeline.runs.engines import paper_means_in_engines
from pipeline.studies.optimize import search as opt

ENGINES = ("pybullet", "mujoco", "ode", "drake")


def means() -> None:
    cfg = OmegaConf.to_object(compose_config("jump", []))
    for dt in (0.001, 0.00025):
        specs = {e: s.with_dt(dt) for e, s in engine_specs(cfg, ENGINES).items()}
        table = paper_means_in_engines(specs)
        print(table.to_string(index=False, float_format=lambda v: f"{v:.1f}"), flush=True)


def ensembles(robot: list[str], engines: list[str]) -> None:
    cfg = OmegaConf.to_object(compose_config("optimize", robot))
    o = cfg.optimize
    for engine in engines:
        start = time.perf_counter()
        row = opt.ensemble_of(cfg, replace(cfg, sim=engine_sim(engine)), o.final_runs, o.final_seed)
        print(engine, {k: v for k, v in row.items() if not isinstance(v, float) or k.startswith("p")},
              f"{time.perf_counter() - start:.0f} s", flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["means"]:
        means()
    else:
        ensembles(["+optimized=best"] if sys.argv[1:2] == ["winner"] else [], sys.argv[2:] or ["drake"])
