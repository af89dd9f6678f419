"""Stage 2: the one-design simulation over a chunk of designs, as an outcome table.

`simulate_chunk` is what a worker process runs. It keeps one `Jumper` (one pybullet client) per
process and configuration, reused across the chunks the process receives: building a client costs
milliseconds, a design about ten.
"""

from __future__ import annotations

import threading

import joblib
import pandas as pd

from pipeline.config import DesignConfig, JumpConfig
from pipeline.jump import Jumper
from pipeline.outcome import Outcome
from pipeline.stages.grid import PARAMETERS

_local = threading.local()  # one client per thread: dask workers may run several threads


def _jumper(cfg: JumpConfig) -> Jumper:
    key = joblib.hash(cfg)
    cached = getattr(_local, "jumper", None)
    if cached is None or cached[0] != key:
        if cached is not None:
            cached[1].close()
        _local.jumper = (key, Jumper(cfg))
    return _local.jumper[1]


def simulate_chunk(cfg: JumpConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """Outcome rows (every `Outcome` field) for the designs, keyed by design_id and coordinates."""
    jumper = _jumper(cfg)
    rows = []
    for row in designs.itertuples(index=False):
        design = DesignConfig(*(float(getattr(row, p)) for p in PARAMETERS))
        rows.append(jumper.run(design)[0].as_row())
    table = pd.DataFrame(rows, columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)
