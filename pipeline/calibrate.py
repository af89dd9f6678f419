"""`python -m pipeline.calibrate [overrides]`: the setting of the paper's unknowns closest to Table 2.

Optuna TPE (seeded) over `conf/unknowns/plausible.yaml`; each trial one cached sweep of `grid` (default
`grid=calib`, 2,401 designs, MuJoCo). The study is an SQLite file in the run directory
(`outputs/calibrate/<overrides>`, no time stamp): the same command again resumes it, and
`calibrate.trials=N` raises the budget. `+calibrated=<name> calibrate.evaluate=true` evaluates a stored
setting (conf/calibrated/<name>.yaml) without searching.
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import StudyConfig
from pipeline.sim.checks import check_sweep_inputs


def _task(dcfg: DictConfig) -> None:
    from pipeline.analyses.calibration import run_calibration

    cfg: StudyConfig = OmegaConf.to_object(dcfg)
    c = cfg.calibrate
    if c.evaluate and c.setting_file:
        cfg = cli.merge_setting(cfg, c.setting_file)
    start_from = cli.merge_setting(cfg, c.start_from) if c.start_from else None
    second = cli.engine_sim(str(c.second_engine)) if c.second_engine is not None else None
    run_calibration(cfg, Path(HydraConfig.get().runtime.output_dir), second, start_from)


def main() -> None:
    cli.run("calibrate", _task, check_sweep_inputs)


if __name__ == "__main__":
    main()
