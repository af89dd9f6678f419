"""The engines' libraries are imported from where they are installed, never from the working directory.

`python -m pipeline` puts the working directory first on `sys.path`, so a folder `ode/` there (a run
directory, say) is imported as `ode`, an empty namespace package, and every ODE design fails with
"module 'ode' has no attribute 'World'" (likewise a `mujoco/` or `pybullet.py`). Importing `pipeline.sim`
installs a finder that looks these names up on `sys.path` without the working directory; when only the
working directory has them, the import fails with an ImportError naming the impostor. Worker processes
import `pipeline.sim` before any engine, so they get the finder too.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import os
import sys
from pathlib import Path

from pipeline.config import ENGINES

LIBRARIES = tuple(entry.library for entry in ENGINES.values())  # the engines' simulator modules


def _is_working_dir(entry: str) -> bool:
    return entry in ("", ".") or os.path.abspath(entry) == os.getcwd()


def impostors(name: str) -> list[str]:
    """What in the working directory would be imported as `name` if it came first on sys.path."""
    cwd = Path.cwd()
    found = [p for p in (cwd / name, cwd / f"{name}.py") if p.exists()]
    found += [p for p in cwd.glob(f"{name}.*.so")]
    return [f"./{p.name}" for p in found]


class InstalledOnly(importlib.abc.MetaPathFinder):
    """Finds LIBRARIES on sys.path minus the working directory (top-level imports only)."""

    def find_spec(self, name, path=None, target=None):  # noqa: ANN001 - importlib's signature
        if path is not None or name not in LIBRARIES:
            return None
        entries = [entry for entry in sys.path if not _is_working_dir(entry)]
        spec = importlib.machinery.PathFinder.find_spec(name, entries, target)
        if spec is not None and spec.origin not in (None, "namespace"):
            return spec
        found = impostors(name)
        if found:
            raise ModuleNotFoundError(f"no installed module named '{name}' ({found[0]} in the working directory "
                                      "is not it)", name=name)
        return None  # not installed anywhere: the usual ModuleNotFoundError


def install() -> None:
    """Put the finder first on sys.meta_path (once) and forget any impostor imported before it."""
    if not any(isinstance(finder, InstalledOnly) for finder in sys.meta_path):
        sys.meta_path.insert(0, InstalledOnly())
    for name in LIBRARIES:
        module = sys.modules.get(name)
        if module is not None and getattr(module, "__file__", None) is None:  # a namespace package
            del sys.modules[name]


def library_problem(engine: str, key: str = "sim.engine") -> str | None:
    """One line saying why `<key>=<engine>` cannot load its library here, or None. The entry points call
    it before a sweep starts, so a missing or shadowed library is not a failure per design."""
    from pipeline.sim.engine import EngineUnavailable, load_module

    install()
    entry = ENGINES[str(engine)]
    try:
        if entry.loader is not None:  # imported: it may come from outside the environment (Debian's ODE)
            load_module(entry)
        elif importlib.util.find_spec(entry.library) is None:  # found, not imported (cheap)
            raise ModuleNotFoundError(f"no module named '{entry.library}'", name=entry.library)
    except (ImportError, EngineUnavailable) as err:
        message = str(err).removeprefix(f"sim.engine={engine}: ")
        if message == str(err):
            message = f"cannot import {entry.library}: {message}; {entry.install}"
        message = f"{key}={engine}: {message}"
        found = impostors(entry.library)
        if found and found[0] not in message:
            message += f" ({found[0]} in the working directory is not it)"
        return message
    return None
