"""`python -m pipeline.compare [grid=coarse] [compare.engines=[pybullet,mujoco]] [compare.dts=[0.001]]`:
the same designs in every engine and timestep, and what survives a change of engine.

Each engine runs with its own `conf/sim/<engine>.yaml` (only dt is set from `compare.dts`), through the
same cached, chunked simulate stage as the sweep, so re-runs cost nothing and `python -m pipeline
sim=<engine>` reuses these results. Writes `engines.md`, its tables and one disagreement figure per
timestep into the run directory (`pipeline.studies.compare.outputs`).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, PipelineConfig
from pipeline.config.rules import require
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.sim.libraries import library_problem


def about(cfg: PipelineConfig) -> str:
    c, designs = cfg.compare, cfg.grid.designs()
    seconds = sum(sweep_seconds(designs, e, dt, cfg.executor) for e in c.engines for dt in c.dts)
    return f"""python -m pipeline.compare [key=value ...]: the same grid in every engine of compare.engines at every
timestep of compare.dts, each engine with its own conf/sim/<engine>.yaml, and how far their outcomes agree:
engines.md, engines.csv, engines_paper_means.csv and disagreement_dt<dt>ms.png in the run directory.

{textwrap.fill(f"Cost: the default ({len(c.engines)} engines x {len(c.dts)} timesteps of the {cfg.grid.step:g} mm "
                f"grid, {designs:,} designs each) takes {duration(seconds)} on this machine's workers; `make engines` "
                "runs grid=coarse. Results are cached: `python -m pipeline sim=<engine>` reuses them.", cli.HELP_WIDTH)}

Examples:
  python -m pipeline.compare grid=coarse
  python -m pipeline.compare grid=smoke compare.engines=[pybullet,mujoco] compare.dts=[0.001]"""


def check_inputs(cfg: PipelineConfig) -> None:
    """At least two runs to compare, and every engine compared must load its library (checked before the
    first grid runs)."""
    c = cfg.compare
    require(bool(c.engines), "compare.engines", c.engines, "must list at least one engine to compare")
    require(len(c.engines) * len(c.dts) > 1, "compare.engines", c.engines, "needs two engines to compare at one "
            "timestep", also=[("compare.dts", c.dts, "needs two timesteps to compare one engine")])
    for i, engine in enumerate(c.engines):
        problem = library_problem(str(engine), f"compare.engines[{i}]")
        if problem is not None:
            raise ConfigError(problem)


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import compare

    compare.write(Path(HydraConfig.get().runtime.output_dir), compare.run(OmegaConf.to_object(dcfg)))


def main() -> None:
    cli.run("pipeline", _task, check_inputs, about=about)


if __name__ == "__main__":
    main()
