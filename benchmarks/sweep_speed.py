"""Designs per second of the simulate stage on 1 and on 2 worker processes (same designs, no cache),
and the parallel efficiency between them.

    .venv/bin/python benchmarks/sweep_speed.py [n_designs]

For the wall time and peak memory of whole sweeps use /usr/bin/time -v, e.g.
    /usr/bin/time -v .venv/bin/python -m pipeline grid=coarse cache_dir=/tmp/bench-cache
"""

from __future__ import annotations

import sys
import tempfile
import time

from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.runner import Runner, jump_slice
from pipeline.stages.grid import make_grid


def main(n: int) -> None:
    cfg = OmegaConf.to_object(compose_config("pipeline", ["grid=coarse", "chunk_size=250"]))
    designs = make_grid(cfg.grid).sample(n, random_state=0).sort_values("design_id")
    rates = {}
    for jobs in (1, 2):
        cfg.executor.n_jobs = jobs
        with tempfile.TemporaryDirectory() as cache:
            runner = Runner(cache, cfg.executor, cfg.chunk_size, log=lambda _: None)
            start = time.perf_counter()
            runner.simulate(f"{jobs} worker(s)", jump_slice(cfg), designs)
            rates[jobs] = n / (time.perf_counter() - start)
        print(f"{jobs} worker(s): {rates[jobs]:7.1f} designs/s")
    print(f"speed-up 2 vs 1: {rates[2] / rates[1]:.2f}x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000)
