"""Files written whole or not at all: a reader never sees half a table, figure or recording."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import pandas as pd


def _umask() -> int:
    """The process's umask (read once, at import: setting it to read it back is not thread-safe)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


FILE_MODE = 0o666 & ~_umask()  # what open() would give a new file: mkstemp's temporary is 0600


def atomic_write(path: Path, write: Callable[[Path], object]) -> Path:
    """Call write(tmp_path), then rename onto `path` (with the mode a plain write would give it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    return path


def write_table(out: Path, name: str, table: pd.DataFrame, csv: bool = True) -> None:
    """`name`.parquet (zstd) and, unless `csv` is false, `name`.csv in `out`."""
    atomic_write(out / f"{name}.parquet", lambda tmp: table.to_parquet(tmp, index=False, compression="zstd"))
    if csv:
        atomic_write(out / f"{name}.csv", lambda tmp: table.to_csv(tmp, index=False))
