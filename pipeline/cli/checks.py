"""Everything checked before a run starts: each combination of the overrides composes and validates, the
paths it names can be used, its executor can run; and a setting file merged onto a config."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import hydra
import yaml
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.cli.messages import UsageError, as_typed, one_line, with_value
from pipeline.cli.overrides import combinations, override_args, reject_unknown, user_overrides
from pipeline.config import CONF_DIR, ConfigError, register_schemas, validate
from pipeline.config.rules import paths
from pipeline.execution.executor import dask_problem


def compose_config(config_name: str, overrides: list[str]) -> DictConfig:
    """Compose `conf/<config_name>.yaml` with overrides, outside of any Hydra run (tests use it)."""
    register_schemas(config_name)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name, overrides=overrides)


def unusable_dir(path: str | Path, write: bool = True) -> str | None:
    """Why `path` cannot be (made) a directory to write in, or None: checked before anything runs, so a
    bad path is one line at start-up instead of a traceback after hours of simulation. Nothing is left
    behind: writability is tried with a temporary directory in the deepest existing ancestor."""
    target = Path(path)
    if target.exists():
        if not target.is_dir():
            return "is a file, not a directory"
        if not write:
            return None
    existing = target
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is a file, not a directory"
    try:
        Path(tempfile.mkdtemp(prefix=".jumpwire-check-", dir=existing)).rmdir()
    except OSError as err:
        return f"cannot {'write' if existing == target else 'create a directory'} in {existing} ({err.strerror})"
    return None


def _check_dir(key: str, path: object, write: bool = True) -> None:
    problem = unusable_dir(str(path), write)
    if problem is not None:
        raise UsageError(f"{key}={path}: {problem}")


def _check_run_dir(config_name: str, args: list[str], first: list[str], write: bool) -> None:
    """Hydra's run directory (`hydra.sweep.dir` with -m) as Hydra will resolve it for this command."""
    multirun = "-m" in args or "--multirun" in args
    own = [a for a in override_args(args) if a not in user_overrides(args)]
    register_schemas(config_name)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name, overrides=[*first, *own], return_hydra_config=True)
        HydraConfig.instance().set_config(cfg)  # ${hydra:...} and ${now:...} resolve as in the run
        key = "hydra.sweep.dir" if multirun else "hydra.run.dir"
        path = OmegaConf.select(cfg, key)
    except (OmegaConfBaseException, hydra.errors.HydraException, ValueError) as err:
        raise UsageError(one_line(err)) from err
    finally:
        GlobalHydra.instance().clear()
    _check_dir(key, path, write or multirun)


def file_problem(path: str | Path) -> str | None:
    """Why `path` cannot be read as a file, or None."""
    target = Path(path)
    if not target.exists():
        return "no such file" + ("" if target.is_absolute() else f" ({target.resolve()})")
    if target.is_dir():
        return "is a directory, not a file"
    if not os.access(target, os.R_OK):
        return "cannot be read (permission denied)"
    return None


def _check_paths(cfg: object) -> None:
    """Every path the config names (`rules.path`), on disk: files to read readable, directories to write
    in usable (`unusable_dir`)."""
    for key, value, kind in paths(cfg):
        problem = file_problem(value) if kind == "file" else unusable_dir(value)
        if problem is not None:
            raise UsageError(f"{key}={value}: {problem}")


def _check_executor(cfg: object, tried: dict[tuple[str, str | None], str | None]) -> None:
    """The executor can run: each (kind, address) tried once per command line (`tried`), not per
    combination of a multirun."""
    executor = getattr(cfg, "executor", None)
    if executor is None:
        return
    where = (str(executor.kind), executor.address)
    if where not in tried:
        tried[where] = dask_problem(executor)
    if tried[where] is not None:
        raise UsageError(tried[where])


def check(config_name: str, overrides: list[str], extra_check: Callable[[object], None] | None = None,
          writes_run_dir: bool = True) -> object:
    """Raise UsageError (one line) if any combination of the overrides is not a valid config, a path it
    names cannot be used (files to read, `cache_dir`, the run directory) or its executor cannot run; return
    the last combination's config."""
    multirun = "-m" in overrides or "--multirun" in overrides
    combos = combinations(user_overrides(overrides), multirun)
    executors: dict[tuple[str, str | None], str | None] = {}
    for combo in combos:
        try:
            composed = compose_config(config_name, combo)
            reject_unknown(composed, combo)
            cfg = OmegaConf.to_object(composed)
        except (OmegaConfBaseException, hydra.errors.HydraException, ValueError) as err:
            raise UsageError(with_value(one_line(err), combo)) from err
        try:
            validate(cfg)
            _check_paths(cfg)
            _check_executor(cfg, executors)
            if extra_check is not None:
                extra_check(cfg)
        except ConfigError as err:
            raise UsageError(as_typed(err, combo)) from err
    GlobalHydra.instance().clear()
    _check_run_dir(config_name, overrides, combos[0], writes_run_dir)
    return cfg


def merge_setting(cfg: object, path: str | Path, key: str) -> object:
    """`cfg` with a setting file (a best.yaml, `# @package _global_`) merged onto it; validated. The file
    is named by the option `key` that gave it, in the error."""
    try:
        new = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cfg), OmegaConf.load(path)))
        validate(new)
    except (OmegaConfBaseException, ValueError, OSError, yaml.YAMLError) as err:
        raise UsageError(f"{key}={path}: {one_line(err)}") from err
    return new
