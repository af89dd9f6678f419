"""Writing a Rerun recording: a fresh stream saved to `<name>.rrd.tmp`, renamed into place when complete,
and the time-series helpers every recording uses (whole columns through `send_columns`)."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

APP_ID = "jumpwire"


def write_recording(path: Path, recording_id: str, name: str, blueprint: rrb.Blueprint,
           fill: Callable[[rr.RecordingStream], None]) -> Path:
    """A fresh stream saving to `<path>.rrd.tmp`, filled by `fill`, then renamed onto `path`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".rrd.tmp")
    rec = rr.RecordingStream(application_id=APP_ID, recording_id=recording_id)
    try:
        rec.save(tmp)
        rec.send_recording_name(name)
        rec.send_blueprint(blueprint)
        fill(rec)
        rec.flush()
    finally:
        rec.disconnect()
    os.replace(tmp, path)
    return path


LINE_WIDTH = 1.5  # [ui points] a plot's curve


def series_style(rec: rr.RecordingStream, entity: str, names: Sequence[str], colors: Sequence[tuple[int, int, int]],
                 widths: Sequence[float] | None = None, **kwargs: object) -> None:
    widths = [LINE_WIDTH] * len(names) if widths is None else list(widths)
    rec.log(entity, rr.SeriesLines(colors=list(colors), names=list(names), widths=widths, **kwargs), static=True)


def scalars(rec: rr.RecordingStream, entity: str, times: np.ndarray, values: np.ndarray) -> None:
    """One row per time; `values` (n,) or (n, m) for m series in one entity."""
    values = np.asarray(values, dtype=float)
    columns = rr.Scalars.columns(scalars=values.reshape(-1))
    if values.ndim == 2:
        columns = columns.partition(np.full(len(values), values.shape[1]))
    rec.send_columns(entity, indexes=[rr.TimeColumn("sim_time", duration=times)], columns=columns)
