"""`python -m pipeline.jump [overrides]`: simulate one design and print its outcome block."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import JumpConfig, TendonModel
from pipeline.sim.checks import check_jump_inputs
from pipeline.sim.jumper import settings_line, simulate
from pipeline.sim.outcome import describe
from pipeline.sim.spec import run_spec


def about(cfg: JumpConfig) -> str:
    return """python -m pipeline.jump [key=value ...]: simulate one design and print its outcome: category and why
the run ended, lift-off, heel and toe heights, landing, and the wire's energy budget. Writes nothing.

Cost: one design, a second or less (plus the start-up).

Examples:
  python -m pipeline.jump design=cluster3 tendon=eq1 sim.dt=0.0005
  python -m pipeline.jump design.x_h=24 design.y_h=-95 design.x_k=1.5 design.y_k=-213.25 sim=mujoco"""


def _task(dcfg: DictConfig) -> None:
    cfg: JumpConfig = OmegaConf.to_object(dcfg)
    spec = run_spec(cfg)
    outcome, _ = simulate(spec)
    d = cfg.design
    print(f"design          x_h {d.x_h:g}, y_h {d.y_h:g}, x_k {d.x_k:g}, y_k {d.y_k:g} mm")
    print(f"settings        {settings_line(spec)}")
    print(describe(outcome, cfg.outcome.height_threshold, cfg.tendon.model == TendonModel.wire))


def main() -> None:
    cli.run("jump", _task, check_jump_inputs, writes_run_dir=False, about=about)


if __name__ == "__main__":
    main()
