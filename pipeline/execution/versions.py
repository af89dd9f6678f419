"""The software a run used (Python, numpy, the engines...), so every report says what its numbers came
from, and whether the installed packages are those of requirements.lock (`make` installs from it)."""

from __future__ import annotations

import importlib.metadata
import platform
import re
from pathlib import Path

from pipeline.config import ENGINES

LIBRARIES = ("numpy", "scipy", "pandas", "scikit-learn", "joblib", "hydra-core")  # and every engine's
LOCK = Path(__file__).resolve().parents[2] / "requirements.lock"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)", re.M)


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def lock_differences(lock: Path = LOCK) -> list[str] | None:
    """`name installed (lock version)` for each locked package installed at another version or not at
    all; None when there is no lock file (an install from a wheel, not a checkout)."""
    if not lock.is_file():
        return None
    differ = []
    for name, pinned in PIN.findall(lock.read_text()):
        try:
            installed = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            installed = "missing"
        if installed != pinned:
            differ.append(f"{_canonical(name)} {installed} (lock {pinned})")
    return differ


def run_versions() -> dict[str, object]:
    """{python, each library and engine: version or 'not installed', lock: agreement}."""
    versions: dict[str, object] = {"python": f"{platform.python_implementation()} {platform.python_version()}"}
    for lib in LIBRARIES:
        try:
            versions[lib] = importlib.metadata.version(lib)
        except importlib.metadata.PackageNotFoundError:
            versions[lib] = "not installed"
    for entry in ENGINES.values():
        versions[entry.library] = entry.version().strip(";") or "not installed"
    differ = lock_differences()
    versions["requirements.lock"] = ("no lock file" if differ is None else
                                     "installed as locked" if not differ else "differs: " + ", ".join(differ))
    return versions


def versions_line(versions: dict[str, object]) -> str:
    """One Markdown line: `Python CPython 3.11.7, numpy 2.4.6, ...`."""
    return ", ".join(f"{name} {value}" for name, value in versions.items())
