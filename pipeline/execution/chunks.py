"""The per-chunk store of simulated tables: Parquet files written by the client (workers may be remote
and share no disk with it), with a CRC per data page, each written whole (`pipeline.atomic`); a file
that does not read back counts as missing and is recomputed."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pandas as pd

from pipeline.atomic import atomic_write


class ChunkStore:
    """Outcome tables of simulated chunks, one Parquet file per chunk key.

    Every data page carries a CRC32 that is verified on reading, so a flipped bit is an unreadable
    file, not a wrong number. Concurrent writers of one key each rename a complete file into place
    (the last one wins; they hold the same table)."""

    def __init__(self, root: Path, log: Callable[[str], None] | None = None):
        self.root = Path(root)
        self.log = log

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.parquet"

    def load(self, key: str) -> pd.DataFrame | None:
        path = self.path(key)
        if not path.exists():
            return None
        try:
            return pd.read_parquet(path, page_checksum_verification=True)
        except Exception as err:  # truncated or corrupted: recompute, never trust it
            if self.log is not None:
                self.log(f"[cache] unreadable chunk {path} ({type(err).__name__}: {_first_line(err)}): recomputing")
            return None

    def save(self, key: str, table: pd.DataFrame) -> None:
        atomic_write(self.path(key), lambda tmp: table.to_parquet(tmp, index=False, write_page_checksum=True))


def _first_line(err: BaseException) -> str:
    text = str(err).strip()
    return text.splitlines()[0][:200] if text else ""
