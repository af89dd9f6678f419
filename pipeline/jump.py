"""`python -m pipeline.jump [overrides]`: simulate one design and print its outcome block; with
`jump.record=true` also write its Rerun recording (the sweep's replay of the design) into a run directory."""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.cli.rundir import recording_line
from pipeline.config import OneJumpConfig, TendonModel
from pipeline.outputs.recordings.jump import record_design
from pipeline.sim.checks import check_jump_inputs
from pipeline.sim.describe import describe
from pipeline.sim.jumper import settings_line, simulate
from pipeline.sim.spec import run_spec

RECORDING = "jump.rrd"  # in the run directory of `jump.record=true`


def about(cfg: OneJumpConfig) -> str:
    return """python -m pipeline.jump [key=value ...]: simulate one design and print its outcome: category and why
the run ended, lift-off, heel and toe heights, landing, and the wire's energy budget. Writes nothing, unless
jump.record=true: then also the jump's Rerun recording (the file a sweep's replay of this design writes) to
outputs/jump/<date>/<time>_<overrides>/jump.rrd (hydra.run.dir=DIR elsewhere), its config in .hydra/, and
prints its path and the command that opens it.

Cost: one design, a second or less (plus the start-up); recording it adds a second or two and about 0.5 MB.

Examples:
  python -m pipeline.jump design=cluster3 tendon=eq1 sim.dt=0.0005
  python -m pipeline.jump +optimized=best sim=mujoco jump.record=true    (make view-best: records, opens)
  python -m pipeline.jump design.x_h=24 design.y_h=-95 design.x_k=1.5 design.y_k=-213.25 sim=mujoco"""


def _task(dcfg: DictConfig) -> None:
    cfg: OneJumpConfig = OmegaConf.to_object(dcfg)
    spec = run_spec(cfg)
    if cfg.jump.record:
        path, outcome = record_design(spec, cfg.design, Path(HydraConfig.get().runtime.output_dir) / RECORDING)
    else:
        outcome, _ = simulate(spec)
    d = cfg.design
    print(f"design          x_h {d.x_h:g}, y_h {d.y_h:g}, x_k {d.x_k:g}, y_k {d.y_k:g} mm")
    print(f"settings        {settings_line(spec)}")
    print(describe(outcome, cfg.outcome.height_threshold, cfg.tendon.model == TendonModel.wire))
    if cfg.jump.record:
        print(recording_line(path))


def main() -> None:
    cli.run("jump", _task, check_jump_inputs, writes_run_dir=False, about=about)


if __name__ == "__main__":
    main()
