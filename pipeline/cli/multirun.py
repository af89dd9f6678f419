"""A Hydra callback that tabulates a multirun: one row per job, from each job's summary.json."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from pipeline.atomic import atomic_write

COLUMNS = ("engine", "dt", "tendon", "designs", "successes", "cluster_sizes", "wall_time_s")


def summarize(sweep_dir: Path) -> pd.DataFrame:
    rows = []
    for path in sorted(sweep_dir.glob("*/summary.json")):
        data = json.loads(path.read_text())
        row: dict[str, Any] = {"job": path.parent.name}
        row.update({k: data.get(k) for k in COLUMNS})
        for item in data.get("stability", []):
            row[f"jaccard_success_dt/{item['factor']}"] = item["jaccard_success"]
        row.update({f"n_{k}": v for k, v in sorted(data.get("categories", {}).items())})
        rows.append(row)
    table = pd.DataFrame(rows)
    counts = [c for c in table.columns if c.startswith("n_")]
    table[counts] = table[counts].fillna(0).astype(int)
    return table


class MultirunSummary(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        table = summarize(sweep_dir)
        atomic_write(sweep_dir / "summary.csv", lambda tmp: table.to_csv(tmp, index=False))
        print(f"[multirun] {len(table)} runs tabulated in {sweep_dir / 'summary.csv'}")
