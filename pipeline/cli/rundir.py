"""A finished sweep's run directory read back: its config and a design's row of its outcome table."""

from __future__ import annotations

import os
import shlex
from pathlib import Path

import pandas as pd
import yaml
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.cli.messages import one_line
from pipeline.config import ConfigError, PipelineConfig, validate

CONFIG = Path(".hydra") / "config.yaml"
HYDRA = Path(".hydra") / "hydra.yaml"
OUTCOMES = "outcomes.parquet"
# Other entry points' run directories (by Hydra's job name): what each is, and what reads it.
OTHER_RUNS = {
    "optimize": ("a search's (python -m pipeline.optimize)", "its answer is optimize.md; copy its best.yaml to "
                 "conf/optimized/<name>.yaml and pass +optimized=<name> to python -m pipeline.jump or pipeline"),
    "calibrate": ("a calibration's (python -m pipeline.calibrate)", "its answer is calibration.md; the same "
                  "command resumes it"),
    "sensitivity": ("a screening's (python -m pipeline.sensitivity)", "its answer is sensitivity.md; the same "
                    "command resumes it"),
    "design": ("a Section 4 procedure's (python -m pipeline.design)", "its answer is its report.md"),
    "compare": ("an engine comparison's (python -m pipeline.compare)", "its answer is its report.md"),
}


def recording_line(path: Path) -> str:
    """The line naming a written recording and the command that opens it (relative below the working
    directory)."""
    shown = os.path.relpath(path)
    shown = str(path) if shown.startswith("..") else shown
    return f"recording {shown}   (open: {shlex.join(['python', '-m', 'pipeline.view', shown])})"


class ReplayInputError(ValueError):
    """Input the user can fix (reported as one line, exit status 2)."""


def load_config(run_dir: Path) -> PipelineConfig:
    """The sweep's composed configuration, saved by Hydra in `run_dir/.hydra/config.yaml`, as typed
    (and validated) `PipelineConfig`."""
    run_dir = Path(run_dir)
    where = f"RUN_DIR={run_dir}"
    if not run_dir.is_dir():
        raise ReplayInputError(f"{where}: {'is a file, not' if run_dir.exists() else 'no such'} run directory")
    path = run_dir / CONFIG
    if not path.is_file():
        raise ReplayInputError(f"{where}: no {CONFIG}: not a `python -m pipeline` run directory")
    other = OTHER_RUNS.get(_job_name(run_dir))
    if other is not None:
        raise ReplayInputError(f"{where}: {other[0]} run directory, not a sweep's (python -m pipeline): {other[1]}")
    try:
        cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(PipelineConfig), OmegaConf.load(path)))
    except (OmegaConfBaseException, ValueError, yaml.YAMLError) as err:
        raise ReplayInputError(f"{where}: {CONFIG}: {one_line(err)}") from err
    try:
        validate(cfg)
    except ConfigError as err:
        raise ReplayInputError(f"{where}: {CONFIG}: {err}") from err
    return cfg


def _job_name(run_dir: Path) -> str | None:
    """The entry point that wrote `run_dir` (Hydra's job name; None if hydra.yaml is missing or unreadable)."""
    try:
        saved = yaml.safe_load((run_dir / HYDRA).read_text())
        return str(saved["hydra"]["job"]["name"])
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return None


def load_row(run_dir: Path, design_id: int) -> pd.Series:
    """The design's row of the sweep's outcome table."""
    path = Path(run_dir) / OUTCOMES
    if not path.is_file():
        raise ReplayInputError(f"RUN_DIR={run_dir}: no {OUTCOMES} (did the sweep finish?)")
    try:
        table = pd.read_parquet(path, filters=[("design_id", "==", int(design_id))])
    except Exception as err:  # pyarrow's errors: a broken file or no design_id column
        raise ReplayInputError(f"RUN_DIR={run_dir}: cannot read design_id {design_id} from {OUTCOMES}: "
                               f"{one_line(err)}") from err
    if table.empty:
        raise ReplayInputError(f"DESIGN_ID={design_id}: not in {path}")
    if len(table) > 1:
        raise ReplayInputError(f"DESIGN_ID={design_id}: {len(table)} rows in {path}, expected one")
    return table.iloc[0]
