"""Cache keys that see code changes, and the per-chunk outcome store.

joblib.Memory keys a function on its own source and arguments, not on the helpers it calls (joblib
#1621). `code_version(module)` therefore hashes the source of the module and of every `pipeline.*`
module it imports, transitively (the config schema and the CLI excepted: config values enter the key
as data), plus the versions of the engines' libraries. It goes into every key.

Simulated chunks are stored by the client as Parquet files (workers may be remote and share no disk
with it), written to a temporary file and renamed, so a killed run leaves no half-written entry; a
file that does not read back (truncated, corrupted) counts as missing and is recomputed.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import importlib.metadata
import importlib.util
import os
import tempfile
from pathlib import Path

import joblib
import pandas as pd

NOT_CODE = {"pipeline", "pipeline.config", "pipeline.cli"}
ENGINE_PREFIX = "pipeline.engine."  # engine modules count only when selected (`engine=`)
LIBRARIES = ("pybullet", "mujoco", "numpy", "scikit-learn")


def _imports(path: Path, package: str) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(package):
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith(package))
    return found


def _source(module: str) -> Path | None:
    """The module's file, or None for names that are not modules (`from pipeline.x import name`)."""
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, AttributeError, ValueError):
        return None
    return Path(spec.origin) if spec and spec.origin and spec.origin.endswith(".py") else None


@functools.cache
def code_version(module: str, engine: str | None = None) -> str:
    """Hash of `module`'s source, its transitive pipeline imports and the engines' library versions;
    of the engine modules only `pipeline.engine.<engine>_engine` counts."""
    selected = f"{ENGINE_PREFIX}{engine}_engine" if engine else None
    seen, todo, parts = set(), [module] + ([selected] if selected else []), []
    while todo:
        name = todo.pop()
        if name in seen or name in NOT_CODE:
            continue
        if name.startswith(ENGINE_PREFIX) and name.endswith("_engine") and name != selected:
            continue
        seen.add(name)
        path = _source(name)
        if path is None:
            continue
        parts.append((name, path.read_text()))
        todo.extend(_imports(path, "pipeline"))
    versions = []
    for lib in LIBRARIES:
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            versions.append((lib, importlib.metadata.version(lib)))
    return joblib.hash((sorted(parts), versions))


def atomic_write(path: Path, write) -> Path:
    """Call write(tmp_path), then rename onto `path`: readers never see a partial file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    return path


class ChunkStore:
    """Outcome tables of simulated chunks, one Parquet file per chunk key."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.parquet"

    def load(self, key: str) -> pd.DataFrame | None:
        path = self.path(key)
        if not path.exists():
            return None
        try:
            return pd.read_parquet(path)
        except Exception:  # truncated or corrupted: recompute, never trust it
            return None

    def save(self, key: str, table: pd.DataFrame) -> None:
        atomic_write(self.path(key), lambda tmp: table.to_parquet(tmp, index=False))
