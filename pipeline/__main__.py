"""`python -m pipeline [overrides]`: the whole study, written into the Hydra run directory."""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import PipelineConfig
from pipeline.sim.checks import check_sweep_inputs


def _task(dcfg: DictConfig) -> None:
    from pipeline.report.write import write_study  # imported here: bad input is reported before these imports
    from pipeline.study.dag import run_study

    cfg: PipelineConfig = OmegaConf.to_object(dcfg)
    results = run_study(cfg, cli.engine_specs(cfg, cfg.compare.engines))
    write_study(Path(HydraConfig.get().runtime.output_dir), results)


def main() -> None:
    cli.run("pipeline", _task, check_sweep_inputs)


if __name__ == "__main__":
    main()
