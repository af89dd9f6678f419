"""Designs per second of the simulate stage on 1 and on 2 worker processes (same designs, no cache),
and the parallel efficiency between them.

    .venv/bin/python benchmarks/sweep_speed.py [n_designs] [overrides ...]     e.g. 4000 sim=mujoco

1 worker simulates in the main process; 2 workers are a loky pool while the main process stores the
chunks. Each setting is timed twice: "cold" includes starting the pool (and each worker importing the
engine and building it), "warm" runs other designs first, as every chunk after the first few of a long
sweep is. For the wall time and peak memory of whole sweeps use /usr/bin/time -v, e.g.
    /usr/bin/time -v .venv/bin/python -m pipeline grid=coarse cache_dir=/tmp/bench-cache
"""

from __future__ import annotations

import sys
import tempfile
import time

from joblib.externals.loky import get_reusable_executor
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.execution.runner import Runner
from pipeline.model.design import make_grid
from pipeline.runs.simulate import simulate
from pipeline.sim.spec import run_spec


def rate(cfg, designs) -> float:
    with tempfile.TemporaryDirectory() as cache:
        runner = Runner(cache, cfg.executor, cfg.chunk_size, log=lambda _: None)
        start = time.perf_counter()
        simulate(runner, f"{cfg.executor.n_jobs} worker(s)", run_spec(cfg).sweep_key(), designs)
        return len(designs) / (time.perf_counter() - start)


def main(n: int, overrides: list[str]) -> None:
    cfg = OmegaConf.to_object(compose_config("pipeline", ["grid=coarse", "chunk_size=250", *overrides]))
    grid = make_grid(cfg.grid)
    designs = grid.sample(n, random_state=0).sort_values("design_id")
    others = grid.drop(designs.index).sample(2 * cfg.chunk_size, random_state=1).sort_values("design_id")
    rates = {}
    for jobs in (1, 2):
        cfg.executor.n_jobs = jobs
        get_reusable_executor().shutdown(wait=True)
        rates[jobs, "cold"] = rate(cfg, designs)
        rate(cfg, others)  # pool up, engines built
        rates[jobs, "warm"] = rate(cfg, designs)
        print(f"{jobs} worker(s): cold {rates[jobs, 'cold']:7.1f} designs/s, warm {rates[jobs, 'warm']:7.1f} designs/s")
    for kind in ("cold", "warm"):
        print(f"speed-up 2 vs 1 ({kind}): {rates[2, kind] / rates[1, kind]:.2f}x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000, sys.argv[2:])
