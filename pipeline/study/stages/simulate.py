"""Stage 2: the one-design simulation over a chunk of designs, as an outcome table.

`simulate_chunk` is what a worker process runs. It keeps one `Jumper` (one engine) per process and
configuration, reused across the chunks the process receives: building an engine costs milliseconds,
a design a few. A chunk goes to `Jumper.run_many` whole, so an engine that runs the wire natively
simulates its designs side by side.
"""

from __future__ import annotations

import threading

import joblib
import pandas as pd

from pipeline.config import DesignConfig, JumpConfig
from pipeline.model.design import PARAMETERS
from pipeline.sim.jumper import Jumper
from pipeline.sim.outcome import Outcome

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
    chunk = [DesignConfig(*(float(getattr(row, p)) for p in PARAMETERS)) for row in designs.itertuples(index=False)]
    rows = [outcome.as_row() for outcome, _ in _jumper(cfg).run_many(chunk)]
    table = pd.DataFrame(rows, columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)
