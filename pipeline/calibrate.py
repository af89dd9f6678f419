"""`python -m pipeline.calibrate [overrides] | --default-study`: the setting of the paper's unknowns closest
to Table 2.

Optuna TPE (seeded) over `conf/unknowns/plausible.yaml`; each trial one cached sweep of `grid` (default
`grid=calib`, 2,401 designs, MuJoCo). The study is an SQLite file in the run directory
(`outputs/calibrate/<overrides>`, no time stamp): the same command again resumes it, and
`calibrate.trials=N` raises the budget. `+calibrated=<name> calibrate.evaluate=true` evaluates a stored
setting (conf/calibrated/<name>.yaml) without searching. Without overrides nothing starts (`--help`).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli
from pipeline.config import ConfigError, StudyConfig
from pipeline.sim.checks import check_sweep_inputs
from pipeline.sim.engine_specs import engine_sim
from pipeline.sim.libraries import library_problem

DEFAULT_STUDY = "--default-study"


def about(cfg: StudyConfig) -> str:
    from pipeline.studies.calibrate.search import plan

    return f"""python -m pipeline.calibrate key=value ... | {DEFAULT_STUDY}: search the paper's unknowns
(conf/unknowns: ranges and reasons) for the setting whose sweep comes closest to the paper's Table 2 (Optuna
TPE, seeded), then re-run the best calibrate.top trials on a finer grid (calibrate.rerun_step, by default half
the search grid's step; calibrate.rerun_step=1.5 re-runs on the paper grid) and in calibrate.second_engine.
Writes calibration.md, best.yaml and the trials into outputs/calibrate/<overrides>/, where calibration.db
keeps the study: the same command again resumes it.

{textwrap.fill(f"Cost of the default study: {plan(cfg, cfg.calibrate.second_engine)}. The re-runs scale with "
                "the study's own grid, and every study prints its plan when it starts. Without overrides nothing "
                f"starts: {DEFAULT_STUDY} runs the default study.",
                cli.HELP_WIDTH)}

Examples:
  python -m pipeline.calibrate grid=smoke calibrate.trials=3
  python -m pipeline.calibrate +calibrated=best calibrate.evaluate=true       evaluate a stored setting
  python -m pipeline.calibrate {DEFAULT_STUDY}                                  the default study (resumes)"""


def check_inputs(cfg: StudyConfig) -> None:
    """The sweep's checks, the setting files (read, merged and validated) and the second engine's library."""
    check_sweep_inputs(cfg)
    c = cfg.calibrate
    for key, path in (("calibrate.setting_file", c.setting_file), ("calibrate.start_from", c.start_from)):
        if path is not None:
            cli.merge_setting(cfg, path, key)
    problem = None if c.second_engine is None else library_problem(str(c.second_engine), "calibrate.second_engine")
    if problem is not None:
        raise ConfigError(problem)


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import calibrate

    cfg: StudyConfig = OmegaConf.to_object(dcfg)
    c = cfg.calibrate
    if c.evaluate and c.setting_file:
        cfg = cli.merge_setting(cfg, c.setting_file, "calibrate.setting_file")
    start_from = cli.merge_setting(cfg, c.start_from, "calibrate.start_from") if c.start_from else None
    second = engine_sim(str(c.second_engine)) if c.second_engine is not None else None
    out = Path(HydraConfig.get().runtime.output_dir)
    calibrate.write(out, calibrate.run(cfg, out, second, start_from))


def main() -> None:
    cli.run("calibrate", _task, check_inputs, about=about, default_flag=DEFAULT_STUDY)


if __name__ == "__main__":
    main()
