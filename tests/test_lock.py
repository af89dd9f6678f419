"""requirements.lock and pyproject.toml agree: every dependency and extra is pinned, with hashes, at a
version its pyproject specifier allows, and the lock holds what the pinned packages themselves require
(so `pip install --require-hashes -r requirements.lock` installs a complete environment)."""

from __future__ import annotations

import importlib.metadata
import re
import tomllib
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parent.parent
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)")


def _lock() -> dict[str, tuple[Version, list[str]]]:
    """{canonical name: (version, hashes)} from requirements.lock (pip's hash-checking format)."""
    pins: dict[str, tuple[Version, list[str]]] = {}
    current = None
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        match = PIN.match(line)
        if match:
            current = canonicalize_name(match.group(1))
            assert current not in pins, f"{current} pinned twice"
            pins[current] = (Version(match.group(2)), [])
        elif current and line.strip().startswith("--hash=sha256:"):
            pins[current][1].append(line.strip().removesuffix("\\").strip())
        elif line.strip() and not line.lstrip().startswith("#"):
            pytest.fail(f"unexpected line in requirements.lock: {line!r}")
    return pins


def _pyproject_requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in project.get("optional-dependencies", {}).values():
        reqs.extend(Requirement(r) for r in extra)
    return reqs


def test_every_pyproject_dependency_is_pinned_within_its_specifier():
    pins = _lock()
    reqs = _pyproject_requirements()
    assert len(reqs) > 15
    for req in reqs:
        name = canonicalize_name(req.name)
        assert name in pins, f"{req} (pyproject.toml) is not in requirements.lock: run `make lock`"
        version = pins[name][0]
        assert req.specifier.contains(version, prereleases=True), \
            f"requirements.lock pins {name}=={version}, outside pyproject's {req}: run `make lock`"


def test_every_pin_has_a_hash_and_the_lock_is_for_python_311():
    pins = _lock()
    assert {"numpy", "pybullet", "mujoco", "import-linter", "optuna", "salib", "statsmodels", "uv"} <= set(pins)
    assert not [name for name, (_, hashes) in pins.items() if not hashes]
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert "--python-version 3.11" in (ROOT / "Makefile").read_text()
    assert SpecifierSet(project["requires-python"]).contains("3.11")


def test_the_lock_holds_what_its_packages_require():
    """Walk the requirements of pyproject and of each pinned package (markers evaluated for this
    interpreter, extras followed), using the metadata of the installed distributions; each must be
    pinned at a version it accepts. Packages installed at another version than the lock are skipped."""
    pins = _lock()
    env = default_environment()
    todo = [(req, frozenset(req.extras)) for req in _pyproject_requirements()]
    seen: set[tuple[str, frozenset[str]]] = set()
    checked = 0
    while todo:
        req, extras = todo.pop()
        name = canonicalize_name(req.name)
        if (name, extras) in seen:
            continue
        seen.add((name, extras))
        assert name in pins, f"{name} (required as {req}) is not in requirements.lock"
        assert req.specifier.contains(pins[name][0], prereleases=True), f"lock {name}=={pins[name][0]} vs {req}"
        try:
            dist = importlib.metadata.distribution(name)
        except importlib.metadata.PackageNotFoundError:
            continue
        if Version(dist.version) != pins[name][0]:
            continue
        checked += 1
        for text in dist.requires or []:
            sub = Requirement(text)
            if sub.marker is None or any(sub.marker.evaluate({**env, "extra": e}) for e in ("", *sorted(extras))):
                todo.append((sub, frozenset(sub.extras)))
    assert checked > 20, "too few locked packages are installed at their locked version to check the lock"


def test_lock_differences_name_each_package_off_the_lock(tmp_path):
    from pipeline.execution.versions import lock_differences

    lock = tmp_path / "requirements.lock"
    numpy = importlib.metadata.version("numpy")
    lock.write_text(f"numpy=={numpy} \\\n    --hash=sha256:00\npybullet==0.0.1 \\\n    --hash=sha256:00\n"
                    "no-such-package-jw==1.0\n")
    assert lock_differences(lock) == [f"pybullet {importlib.metadata.version('pybullet')} (lock 0.0.1)",
                                      "no-such-package-jw missing (lock 1.0)"]
    assert lock_differences(tmp_path / "absent.lock") is None
