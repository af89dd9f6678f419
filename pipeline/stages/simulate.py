"""Stage 2: the one-design simulation over a chunk of designs, as an outcome table.

`simulate_chunk` is what a worker process runs. It keeps one `Jumper` (one pybullet client) per
process and configuration, reused across the chunks the process receives: building a client costs
milliseconds, a design about ten.
"""

from __future__ import annotations

import joblib
import pandas as pd

from pipeline.config import DesignConfig, JumpConfig
from pipeline.jump import Jumper
from pipeline.outcome import Outcome
from pipeline.stages.grid import PARAMETERS

_jumpers: dict[str, Jumper] = {}


def _jumper(cfg: JumpConfig) -> Jumper:
    key = joblib.hash(cfg)
    if key not in _jumpers:
        for old in _jumpers.values():
            old.close()
        _jumpers.clear()
        _jumpers[key] = Jumper(cfg)
    return _jumpers[key]


def simulate_chunk(cfg: JumpConfig, designs: pd.DataFrame) -> pd.DataFrame:
    """Outcome rows (every `Outcome` field) for the designs, keyed by design_id and coordinates."""
    jumper = _jumper(cfg)
    rows = []
    for row in designs.itertuples(index=False):
        design = DesignConfig(*(float(getattr(row, p)) for p in PARAMETERS))
        rows.append(jumper.run(design)[0].as_row())
    table = pd.DataFrame(rows, columns=Outcome.columns())
    return pd.concat([designs.reset_index(drop=True), table], axis=1)
