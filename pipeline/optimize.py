"""`python -m pipeline.optimize [overrides] | --default-study`: search for a robot that lands. Optuna TPE over
`search` (conf/search: pulleys, wire ends, crouch, foot, tension, landing PD), each trial scored by its
ensemble's Wilson lower bound under the robust group's factors (MuJoCo); the best trials re-run on fresh
members and the winner checked in `optimize.verify`. The study is an SQLite file in
`outputs/optimize/<overrides>`: the same command resumes it. Without overrides nothing starts (`--help`)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import optuna
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, OptimizeStudyConfig
from pipeline.execution.cost import duration, optimize_seconds
from pipeline.sim.libraries import library_problem

DEFAULT_STUDY = "--default-study"


def about(cfg: OptimizeStudyConfig) -> str:
    o = cfg.optimize
    cost = duration(optimize_seconds(o.trials, cfg.executor, bool(o.engines)))
    engines = f"{cfg.sim.engine}, then {' and '.join(map(str, o.engines))} from rung {o.engine_rung or o.rungs[-1]}" \
        if o.engines else str(cfg.sim.engine)
    return f"""python -m pipeline.optimize key=value ... | {DEFAULT_STUDY}: search for a robot that lands reliably.
Each trial is a robot and its design from conf/search (pulleys, wire ends, crouch, foot, tension, landing
PD: ranges and reasons), scored by the Wilson lower bound of p_success over its ensemble (the robust group's
factors; by default a builder's tolerances, robust=builder, and from the last rung the worst engine's bound),
its runs growing over optimize.rungs for the trials worth it. The best optimize.top trials run
again on optimize.final_runs fresh members; the winner also in optimize.verify. Writes optimize.md,
best.yaml (for +optimized=<name>), tables and a recording into outputs/optimize/<overrides>/, where
optimize.db keeps the study: the same command again resumes it.

{textwrap.fill(f"Cost of the default study (from conf/optimized/best.yaml, {o.trials} trials, {engines}): {cost} on "
               "this machine, then a few minutes for the re-runs and the checks in optimize.verify. Without "
               f"overrides nothing starts: {DEFAULT_STUDY} runs the default study.", cli.HELP_WIDTH)}

Examples:
  python -m pipeline.optimize optimize.trials=100                    a short study (a few minutes)
  python -m pipeline.optimize {DEFAULT_STUDY}                        the default study (resumes)
  python -m pipeline.optimize optimize.seed=1 search.tension.high=15 another seed, a narrower range"""


def check_inputs(cfg: OptimizeStudyConfig) -> None:
    """The libraries of the engines the winner is checked in and the search runs in."""
    for key in ("verify", "engines"):
        for engine in getattr(cfg.optimize, key):
            problem = library_problem(str(engine), f"optimize.{key}")
            if problem is not None:
                raise ConfigError(problem)
    if str(cfg.sim.engine) in map(str, cfg.optimize.engines):
        raise ConfigError(f"optimize.engines={[str(e) for e in cfg.optimize.engines]}: must not name sim.engine="
                          f"{cfg.sim.engine} (the search's own engine runs every rung)")


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import optimize

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    out = Path(HydraConfig.get().runtime.output_dir)
    optimize.write(out, optimize.run(OmegaConf.to_object(dcfg), out))


def main() -> None:
    cli.run("optimize", _task, check_inputs, about=about, default_flag=DEFAULT_STUDY)


if __name__ == "__main__":
    main()
