"""`python -m pipeline.design [overrides]`: Section 4 run forwards. For the robot, at its own crouch and at
the nearest crouch whose centre of mass lies over the toe, the designs whose toe force is vertical for K
(given with `procedure.k=[...]`, or the values that fit the buildable region) are simulated, nominal and as
robust ensembles, beside the best designs of the grid's study; writes procedure.md into the run directory."""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.sim.checks import check_sweep_inputs


def _task(dcfg: DictConfig) -> None:
    from pipeline.report.design import write_procedure
    from pipeline.study.procedure import run_procedure

    write_procedure(Path(HydraConfig.get().runtime.output_dir), run_procedure(OmegaConf.to_object(dcfg)))


def main() -> None:
    cli.run("procedure", _task, check_sweep_inputs)


if __name__ == "__main__":
    main()
