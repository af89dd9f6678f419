"""Markdown tables for report.md and the other reports (one formatter, so every report reads alike)."""

from __future__ import annotations

import math

import pandas as pd


def markdown_table(table: pd.DataFrame, floatfmt: str = ".2f") -> str:
    if table.empty:
        return "_(none)_"
    cols = list(table.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "---|" * len(cols)]
    for row in table.itertuples(index=False):
        cells = [format(v, floatfmt) if isinstance(v, float) and not math.isnan(v) else
                 ("-" if isinstance(v, float) else str(v)) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
