"""`python -m pipeline.margin [overrides]`: the tolerance margin of one robot (by default the search's
start, `optimized=best`, under `robust=builder`): its p_success in each of `margin.engines` as every range
of the robust group is scaled by each of `margin.scales`, on `margin.runs` fresh members (the same at every
scale and in every engine), the scale at which the Wilson lower bound falls below p_min, and which factor the
failures come from.
Writes margin.md, its tables and margin.png into outputs/margin/<overrides>/."""

from __future__ import annotations

import sys
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, OptimizeStudyConfig
from pipeline.sim.libraries import library_problem


def about(cfg: OptimizeStudyConfig) -> str:
    m = cfg.margin
    return f"""python -m pipeline.margin key=value ...: the tolerance margin of one robot.
The robot, design and robust group as for the search (conf/optimize.yaml: optimized=best, robust=builder);
its p_success with a 95 % Wilson interval in each engine of margin.engines ({', '.join(map(str, m.engines))}) as
every range of the robust group is scaled by margin.scales ({', '.join(f'{s:g}' for s in m.scales)}), on
margin.runs={m.runs} members of seed margin.seed={m.seed} (the same members at every scale and in every engine),
the scale at which p_low falls below robust.p_min, and the failures attributed to the factors.
Cost: engines x scales x runs jumps (docs/robust.md, "Tolerance margin", gives measured times).

Example:
  python -m pipeline.margin optimized=best robust=builder margin.engines=[mujoco] margin.runs=128"""


def check_inputs(cfg: OptimizeStudyConfig) -> None:
    for engine in cfg.margin.engines:
        problem = library_problem(str(engine), "margin.engines")
        if problem is not None:
            raise ConfigError(problem)


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import margin

    out = Path(HydraConfig.get().runtime.output_dir)
    margin.write(out, margin.run(OmegaConf.to_object(dcfg), "python -m pipeline.margin " + " ".join(sys.argv[1:])))
    print(f"margin: {out / 'margin.md'}")


def main() -> None:
    cli.run("margin", _task, check_inputs, about=about)


if __name__ == "__main__":
    main()
