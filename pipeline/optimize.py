"""`python -m pipeline.optimize [overrides]`: search for a robot that lands. Optuna TPE over `search`
(conf/search: pulleys, wire ends, crouch, foot, tension, landing PD), each trial scored by its ensemble's
Wilson lower bound under the robust group's factors (MuJoCo); the best trials re-run on fresh members and
the winner checked in `optimize.verify`. The study is an SQLite file in `outputs/optimize/<overrides>`:
the same command resumes it. Writes optimize.md, the winner as best.yaml, tables and a recording."""

from __future__ import annotations

from pathlib import Path

import optuna
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import OptimizeStudyConfig


def _task(dcfg: DictConfig) -> None:
    from pipeline.report.optimize import write_optimization
    from pipeline.study.optimize import run_optimization

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    cfg: OptimizeStudyConfig = OmegaConf.to_object(dcfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    sims = {str(e): cli.engine_sim(str(e)) for e in cfg.optimize.verify if str(e) != str(cfg.sim.engine)}
    write_optimization(out, run_optimization(cfg, out, sims))


def main() -> None:
    cli.run("optimize", _task)


if __name__ == "__main__":
    main()
