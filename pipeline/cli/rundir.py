"""A finished sweep's run directory read back: its config and a design's row of its outcome table."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.cli.compose import one_line
from pipeline.config import ConfigError, PipelineConfig, validate

CONFIG = Path(".hydra") / "config.yaml"
OUTCOMES = "outcomes.parquet"


class ReplayInputError(ValueError):
    """Input the user can fix (reported as one line, exit status 2)."""


def load_config(run_dir: Path) -> PipelineConfig:
    """The sweep's composed configuration, saved by Hydra in `run_dir/.hydra/config.yaml`, as typed
    (and validated) `PipelineConfig`."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReplayInputError(f"{run_dir}: no such run directory")
    path = run_dir / CONFIG
    if not path.is_file():
        raise ReplayInputError(f"{path}: no saved config (is {run_dir} a `python -m pipeline` run directory?)")
    try:
        cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(PipelineConfig), OmegaConf.load(path)))
    except (OmegaConfBaseException, ValueError) as err:  # yaml errors are ValueErrors too
        raise ReplayInputError(f"{path}: {one_line(err)}") from err
    try:
        validate(cfg)
    except ConfigError as err:
        raise ReplayInputError(f"{path}: {err}") from err
    return cfg


def load_row(run_dir: Path, design_id: int) -> pd.Series:
    """The design's row of the sweep's outcome table."""
    path = Path(run_dir) / OUTCOMES
    if not path.is_file():
        raise ReplayInputError(f"{path}: no outcome table (did the sweep finish?)")
    try:
        table = pd.read_parquet(path, filters=[("design_id", "==", int(design_id))])
    except Exception as err:  # pyarrow's errors: a broken file or no design_id column
        raise ReplayInputError(f"{path}: cannot read design_id {design_id}: {one_line(err)}") from err
    if table.empty:
        raise ReplayInputError(f"design_id={design_id}: not in {path}")
    if len(table) > 1:
        raise ReplayInputError(f"design_id={design_id}: {len(table)} rows in {path}, expected one")
    return table.iloc[0]
