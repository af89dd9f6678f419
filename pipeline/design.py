"""`python -m pipeline.design [overrides]`: Section 4 run forwards. For the robot, at its own crouch and at
the nearest crouch whose centre of mass lies over the toe, the designs whose toe force is vertical for K
(given with `procedure.k=[...]`, or the values that fit the buildable region) are simulated, nominal and as
robust ensembles, beside the best designs of the grid's study; writes procedure.md into the run directory."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import PipelineConfig, ProcedureStudyConfig
from pipeline.execution.cost import duration, sweep_seconds
from pipeline.model.design import make_grid
from pipeline.sim.checks import check_sweep_inputs

if TYPE_CHECKING:
    from pipeline.studies.design import GridStudy


def about(cfg: ProcedureStudyConfig) -> str:
    grid = len(make_grid(cfg.grid)) if cfg.procedure.compare_grid else 0
    cost = duration(sweep_seconds(grid, cfg.sim.engine, cfg.sim.dt, cfg.executor))
    return f"""python -m pipeline.design key=value ...: Section 4 run forwards for the robot. At its crouch and at the
nearest crouch that puts the centre of mass over the toe (procedure.crouch), the designs whose toe force is
vertical for K = -Fy/T (procedure.k, or the values that fit where pulleys may go) are sampled, simulated
nominally and as robust ensembles, and set beside the best designs of the grid's own study. Writes
procedure.md, candidates.csv and procedure_loci.png into outputs/design/<date>/<time>_<overrides>/.

Cost: the grid's study per crouch ({grid:,} designs in {cfg.sim.engine}: {cost} each, nominal part) plus
the candidates' ensembles (seconds).

Examples:
  python -m pipeline.design                                   the paper's robot, both crouches, coarse grid
  python -m pipeline.design tendon=eq1 procedure.k=[0.15]     the paper's Eq. (1), one K
  python -m pipeline.design robot=scaled actuator=strong      your own robot"""


def grid_study(cfg: PipelineConfig) -> GridStudy:
    """The grid's own study at one crouch: the sweep, as much of it as the procedure sets beside its candidates."""
    from pipeline.studies import sweep
    from pipeline.studies.design import GridStudy

    r = sweep.run(cfg, {})
    return GridStudy(len(r.designs), r.solutions, r.robust.table if r.robust is not None else None)


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import design

    design.write(Path(HydraConfig.get().runtime.output_dir), design.run(OmegaConf.to_object(dcfg), grid_study))


def main() -> None:
    cli.run("procedure", _task, check_sweep_inputs, about=about)


if __name__ == "__main__":
    main()
