"""Cache keys that see code changes.

joblib.Memory keys a function on its own source and arguments, not on the helpers it calls (joblib
#1621). `code_version(module)` therefore hashes the source of the module and of every `pipeline.*`
module it imports, transitively (of the engine modules only the selected engine's), plus the versions
of numpy, scikit-learn and the selected engine's library. It goes into every key.

The sources hashed are those of the code this process runs: every file of the package is read once,
when this module is imported (at start-up, with the rest of the package), not when a stage first asks
for its version hours later, after someone may have edited the checkout. Worker processes import the
simulation code when they start, so `changed_sources` tells the runner when a file it hashed differs
on disk now: results computed from then on could come from either version and are not stored.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import importlib.metadata
import importlib.util
from pathlib import Path

import joblib

from pipeline.config import ENGINES

NOT_CODE = {"pipeline", "pipeline.cli"}
ENGINE_MODULES = {entry.module for entry in ENGINES.values()}  # count only when selected (`engine=`)
LIBRARIES = ("numpy", "scikit-learn")

Stamp = tuple[int, int] | None  # (mtime_ns, size) of a file, None if it is gone


def _stamp(path: Path) -> Stamp:
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_mtime_ns, st.st_size


def _snapshot(package: Path) -> dict[Path, tuple[str, Stamp]]:
    files = {}
    for path in package.rglob("*.py"):
        stamp = _stamp(path)  # before reading: a write in between shows up as a change later
        with contextlib.suppress(OSError, UnicodeDecodeError):
            files[path.resolve()] = (path.read_text(), stamp)
    return files


# The package's sources as this process loaded them (read at import, i.e. at start-up).
_LOADED = _snapshot(Path(__file__).resolve().parent)
# What each code_version hashed: (module, engine) -> [(path, text, stamp)].
_HASHED: dict[tuple[str, str | None], list[tuple[Path, str, Stamp]]] = {}


def _read(path: Path) -> tuple[str, Stamp]:
    """The source as loaded at start-up; files outside the package (or new ones) as they are now."""
    loaded = _LOADED.get(path.resolve())
    if loaded is not None:
        return loaded
    stamp = _stamp(path)
    return path.read_text(), stamp


@functools.cache  # one parse per file: the modules' closures overlap
def _imports(source: str, package: str) -> frozenset[str]:
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(package):
            found.add(node.module)
            found.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith(package))
    return frozenset(found)


@functools.cache
def _source(module: str) -> Path | None:
    """The module's file, or None for names that are not modules (`from pipeline.x import name`)."""
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, AttributeError, ValueError):
        return None
    return Path(spec.origin) if spec and spec.origin and spec.origin.endswith(".py") else None


@functools.cache
def code_version(module: str, engine: str | None = None) -> str:
    """Hash of `module`'s source, its transitive pipeline imports (of the engine modules only the selected
    engine's) and the libraries' versions."""
    selected = ENGINES[engine].module if engine else None
    seen, todo, parts, hashed = set(), [module] + ([selected] if selected else []), [], []
    while todo:
        name = todo.pop()
        if name in seen or name in NOT_CODE:
            continue
        if name in ENGINE_MODULES and name != selected:
            continue
        seen.add(name)
        path = _source(name)
        if path is None:
            continue
        text, stamp = _read(path)
        parts.append((name, text))
        hashed.append((path, text, stamp))
        todo.extend(_imports(text, "pipeline"))
    versions = [(ENGINES[engine].library, ENGINES[engine].version())] if engine else []
    for lib in LIBRARIES:
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            versions.append((lib, importlib.metadata.version(lib)))
    _HASHED[(module, engine)] = hashed
    return joblib.hash((sorted(parts), versions))


def changed_sources(module: str, engine: str | None = None) -> list[str]:
    """The files `code_version(module, engine)` hashed whose content on disk differs now (a stat per
    file; the file is read again only if its size or time changed)."""
    code_version(module, engine)
    changed = []
    for k, (path, text, stamp) in enumerate(_HASHED[(module, engine)]):
        now = _stamp(path)
        if now == stamp:
            continue
        try:
            same = now is not None and path.read_text() == text
        except (OSError, UnicodeDecodeError):
            same = False
        if same:  # touched, not changed: remember the new stamp
            _HASHED[(module, engine)][k] = (path, text, now)
        else:
            changed.append(str(path))
    return changed
