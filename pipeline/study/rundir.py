"""A finished sweep's run directory read back: its config, a design's row, and the replay of a design
that must reproduce that row exactly (deterministic simulations; NaN equals NaN)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.cli import one_line
from pipeline.config import ConfigError, DesignConfig, PipelineConfig, jump_slice, validate
from pipeline.model.design import PARAMETERS
from pipeline.sim.jumper import Jumper, settings_line
from pipeline.sim.outcome import Outcome
from pipeline.sim.spec import run_spec
from pipeline.study.replay import write_jump_recording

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


def replay_design(run_dir: Path, design_id: int, out: Path | None = None) -> tuple[Path, dict]:
    """Re-simulate design `design_id` of the sweep in `run_dir` with its own config and write its
    recording to `out` (default `run_dir/replay/design_<id>.rrd`).

    Returns (recording path, differences): {field: (table value, replayed value)} of the `Outcome`
    fields that differ from the sweep's row, empty when the replay reproduces it exactly. Raises
    ReplayInputError (a ValueError) for bad input."""
    path, diff, _, _ = replay(Path(run_dir), design_id, out)
    return path, diff


def replay(run_dir: Path, design_id: int, out: Path | None) -> tuple[Path, dict, Outcome, DesignConfig]:
    cfg = load_config(run_dir)
    row = load_row(run_dir, design_id)
    if out is not None and Path(out).suffix != ".rrd":
        raise ReplayInputError(f"--out={out}: must end in .rrd")
    path = Path(out) if out is not None else run_dir / "replay" / f"design_{int(design_id)}.rrd"
    design = DesignConfig(*(float(row[p]) for p in PARAMETERS))
    jcfg = jump_slice(cfg)
    jumper = Jumper(jcfg)
    try:
        outcome, traj = jumper.run(design, record=True)
    finally:
        jumper.close()
    if traj is None:
        raise ReplayInputError(f"design_id={design_id}: {outcome.category} ({outcome.stop_reason}), not simulated: "
                               "nothing to replay")
    wire = jumper.spec.with_design(design).wire()
    written = write_jump_recording(path, jumper.robot, wire, traj, outcome, design, settings_line(run_spec(jcfg)),
                                   jcfg.outcome.height_threshold)
    return written, outcome.differences(row), outcome, design
