"""A study's figures and tables declared once: each file's name, what draws it from which fields of the
study's results, and the report section that shows it. The writer writes the declared files and the report
names them through the same declarations, so a file name is never repeated by hand."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.atomic import atomic_write, write_table


def _always(_: Any) -> bool:
    return True


class NotDrawn(Exception):  # noqa: N818 (a file left out is not an error)
    """Raised by a draw these results cannot give (e.g. too few trials for a plot): the file is left out."""


@dataclass(frozen=True)
class Output:
    """One file of a study's run directory."""

    name: str  # its file name
    fields: tuple[str, ...]  # the results fields it is drawn from
    draw: Callable[[Path, Any], object]  # writes the file at a path from the study's results
    section: str  # the report section that shows or cites it
    written: Callable[[Any], bool] = _always  # whether these results have it (e.g. a table only if not empty)

    def cited(self) -> str:
        return f"`{self.name}`"

    def image(self) -> str:
        return f"![{Path(self.name).stem}]({self.name})"


def table(stem: str, field: str, section: str, view: Callable[[Any], pd.DataFrame] | None = None,
          written: Callable[[Any], bool] = _always, csv: bool = True) -> Output:
    """A results field written as `stem`.csv and `stem`.parquet (`view`: the table to write, if not the field
    itself; `csv=False`: the Parquet file only, for a table too large to read as text)."""
    def draw(path: Path, results: Any) -> None:
        write_table(path.parent, stem, view(results) if view is not None else getattr(results, field), csv=csv)

    return Output(f"{stem}.csv" if csv else f"{stem}.parquet", (field,), draw, section, written)


def files(name: str, field: str, section: str, view: Callable[[Any], dict[str, bytes]] | None = None,
          written: Callable[[Any], bool] = _always) -> Output:
    """A results field of {relative path: bytes} (recordings made while the study ran) written as they are
    (`view`: those files, if not the field itself); their paths and `name`, what the report cites (a folder or a
    pattern), are relative to the run directory."""
    def draw(path: Path, results: Any) -> None:
        out = path.parents[len(Path(name).parts) - 1]
        for relative, data in (view(results) if view is not None else getattr(results, field)).items():
            atomic_write(out / relative, lambda tmp, data=data: tmp.write_bytes(data))

    return Output(name, (field,), draw, section, written)


def write_outputs(out: Path, outputs: Iterable[Output], results: Any, log: Callable[[str], object] = print
                  ) -> list[Output]:
    """Every declared file these results have, in `out`; returns those written, in declared order."""
    written = []
    for o in (o for o in outputs if o.written(results)):
        try:
            o.draw(out / o.name, results)
        except NotDrawn as why:
            log(f"{o.name} not drawn: {why}")
            continue
        written.append(o)
    return written


def in_section(outputs: Iterable[Output], section: str) -> list[Output]:
    return [o for o in outputs if o.section == section]
