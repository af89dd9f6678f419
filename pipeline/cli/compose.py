"""Hydra entry points that turn bad input into one readable line and exit status 2.

Hydra reports composition errors (unknown key, wrong type, missing group option) with a multi-line
message and exit status 1, and our physical rules (`config.validate`) run only inside the task. So
before handing control to `hydra.main`, every entry point composes the same overrides once (each
combination of a multirun sweep), validates the result and checks what it will read and write on disk
and the executor it will use; anything wrong is reported as `error: <key>=<value>: <rule>` on stderr,
naming the key and the value as the user typed them. `--help` says what the entry point does and costs.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import re
import shlex
import sys
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

import hydra
import yaml
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.cli.keys import schema_reason, section_keys, unknown_key
from pipeline.config import CONF_DIR, ConfigError, JumpConfig, SimConfig, StudyConfig, register_schemas, validate
from pipeline.config.rules import leaf_fields, paths, rules_of
from pipeline.execution.executor import dask_problem
from pipeline.execution.executor import session as executor_session
from pipeline.sim.spec import RunSpec, run_spec

MAX_CHECKED_COMBINATIONS = 256
HELP_WIDTH = 110  # characters per line of an entry point's --help


class UsageError(Exception):
    """Input the user can fix; reported as one line, exit status 2."""


def one_line(err: BaseException) -> str:
    """Hydra's and OmegaConf's messages span lines and hide the reason in `__cause__`
    ('Could not override ...' caused by "Key 'foo' not in 'SimConfig'  full_key: sim.foo"); keep
    what names the key, the value and the rule."""
    if isinstance(err, yaml.MarkedYAMLError):
        mark = err.problem_mark
        return f"not valid YAML: {err.problem}" + (f" (line {mark.line + 1}, column {mark.column + 1})" if mark else "")
    texts = [str(err)]
    if err.__cause__ is not None:
        texts.append(str(err.__cause__))
    lines = [line.strip() for text in texts for line in text.splitlines() if line.strip()]
    if not lines:
        return type(err).__name__
    key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), "")
    cause = [line.strip() for line in str(err.__cause__ or "").splitlines() if line.strip()]
    reason = next((line for line in lines if line.startswith(("Key '", "Value '"))), cause[0] if cause else lines[0])
    reason = schema_reason(err.__cause__ or err) or reason
    merging = "Error merging override "
    if lines[0].startswith(merging):  # names the override as typed: key and value
        key = lines[0][len(merging):]
    missing = re.search(r"Could not find '([\w/]+)/(\w[^']*)'", lines[0])
    if "Available options" in str(err):
        after = lines[lines.index(next(x for x in lines if x.startswith("Available options"))) + 1:]
        choices = [x for x in itertools.takewhile(lambda x: not x.startswith("Config search path"), after)]
        reason = f"{lines[0]} (available: {', '.join(choices)})"
        if missing:  # a group option that does not exist: named as typed, group=option
            key, reason = missing.group(1).replace("/", "."), (f"no conf/{missing.group(1)}/{missing.group(2)}.yaml "
                                                              f"(available: {', '.join(choices)})")
    unknown_group = re.match(r"Could not override '([\w.]+)'", lines[0])
    if unknown_group and not key:
        key = unknown_group.group(1)
    return f"{key}: {reason}" if key else reason


def _with_value(message: str, combo: list[str]) -> str:
    """`key: rule` -> `key=value: rule` when an override typed that key or one below it (Hydra names only the
    key)."""
    key, sep, rule = message.partition(": ")
    if sep and "=" not in key:
        for text in combo:
            typed = text.split("=", 1)[0].lstrip("+~")
            if (typed == key or typed.startswith(f"{key}.")) and "=" in text:
                return f"{text.lstrip('+~')}: {rule}"
    return message


HYDRA_VALUED_FLAGS = ("--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name", "-cn",
                      "--config-dir", "-cd", "--experimental-rerun")  # Hydra's flags that take the next argument


def _overrides(args: list[str]) -> list[str]:
    """The overrides among the command-line arguments: not flags, not the values of Hydra's flags."""
    return [a for i, a in enumerate(args) if not a.startswith("-") and not (i and args[i - 1] in HYDRA_VALUED_FLAGS)]


def _user_overrides(args: list[str]) -> list[str]:
    """The config's overrides among the command-line arguments (not hydra's own)."""
    keep = []
    for arg in _overrides(args):
        key = arg.split("=", 1)[0].lstrip("+~")
        if key.startswith("hydra.") or key.startswith("hydra/") or key == "hydra":
            continue
        keep.append(arg)
    return keep


def _combinations(overrides: list[str], multirun: bool = True) -> list[list[str]]:
    """Expand sweep overrides (a=1,2) into the plain override lists Hydra's multirun will run (all of
    them up to MAX_CHECKED_COMBINATIONS, else a set that holds every swept value at least once). Without
    `multirun` a sweep is an error (Hydra's own message spans five lines)."""
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except Exception as err:  # hydra raises its own OverrideParseException
        raise UsageError(one_line(err)) from err
    choices = []
    for override, text in zip(parsed, overrides, strict=True):
        if override.is_sweep_override() and not multirun:
            raise UsageError(f"{text.lstrip('+~')}: a comma list sweeps its values, one run each, which needs -m "
                             f"(--multirun); a list value is written in brackets: {override.get_key_element()}=[...]")
        if override.is_sweep_override():
            key = override.get_key_element()
            choices.append([f"{key}={value}" for value in override.sweep_string_iterator()])
        else:
            choices.append([text])
    if not choices:
        return [[]]
    if math.prod(len(c) for c in choices) <= MAX_CHECKED_COMBINATIONS:
        return [list(c) for c in itertools.product(*choices)]
    # Too many to compose each: every value of every sweep at least once, the others at their first value.
    first = [c[0] for c in choices]
    combos = [first]
    for k, values in enumerate(choices):
        combos.extend(first[:k] + [value] + first[k + 1:] for value in values[1:])
    return combos


def unknown_keys(node: DictConfig, prefix: str = "") -> list[str]:
    """Dotted keys of `node` that its dataclass schema does not declare. Hydra's `+key=value` (and
    `++`) adds keys even to struct configs, and `OmegaConf.to_object` keeps them as stray attributes
    that no code reads, so a typo would silently run with the default."""
    schema = node._metadata.object_type
    fields = {f.name for f in dataclasses.fields(schema)} if dataclasses.is_dataclass(schema) else None
    found = []
    for key in node:
        full = f"{prefix}{key}"
        if fields is not None and key not in fields:
            found.append(full)
            continue
        child = node._get_node(key)
        if isinstance(child, DictConfig) and not child._is_none() and not child._is_missing():
            found.extend(unknown_keys(child, f"{full}."))
    return found


def _override_for(key: str, combo: list[str]) -> str:
    """The override as typed (without its `+`/`++`) that set `key` or a parent of it; else the key."""
    for text in reversed(combo):
        name = text.split("=", 1)[0].lstrip("+~")
        if key == name or key.startswith(f"{name}."):
            return text.lstrip("+~") if "=" in text else f"{key}=<deleted>"
    return key


def _reject_unknown(cfg: DictConfig, combo: list[str]) -> None:
    extra = unknown_keys(cfg)
    if extra:
        key = extra[0]
        parent = key.rpartition(".")[0]
        schema = (OmegaConf.select(cfg, parent) if parent else cfg)._metadata.object_type
        raise UsageError(f"{_override_for(key, combo)}: {unknown_key(key, section_keys(schema))}")


def compose_config(config_name: str, overrides: list[str]) -> DictConfig:
    """Compose `conf/<config_name>.yaml` with overrides, outside of any Hydra run (tests use it)."""
    register_schemas()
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
    own = [a for a in _overrides(args) if a not in _user_overrides(args)]
    register_schemas()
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


def _as_typed(err: ConfigError, combo: list[str]) -> str:
    """The error worded for the key the user typed (the value as typed too); a key of a group the user
    chose (`robust=fixed_dt`) next; else as raised."""
    typed = {_dotted(text.split("=", 1)[0].lstrip("+~")): text.lstrip("+~") for text in combo if "=" in text}
    ranked = []
    for i, (key, value, rule) in enumerate(err.wordings):
        dotted = _dotted(key)
        if dotted in typed:
            ranked.append((0, i, f"{typed[dotted]}: {rule}"))
        elif any(dotted.startswith(f"{name}.") for name in typed):
            ranked.append((1, i, f"{key}={value}: {rule}"))
    return min(ranked)[2] if ranked else str(err)


def _dotted(key: str) -> str:
    """`robot.stop_lower_deg[0]` and `robot.stop_lower_deg.0` alike."""
    return key.replace("[", ".").replace("]", "")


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
    combos = _combinations(_user_overrides(overrides), multirun)
    executors: dict[tuple[str, str | None], str | None] = {}
    for combo in combos:
        try:
            composed = compose_config(config_name, combo)
            _reject_unknown(composed, combo)
            cfg = OmegaConf.to_object(composed)
        except (OmegaConfBaseException, hydra.errors.HydraException, ValueError) as err:
            raise UsageError(_with_value(one_line(err), combo)) from err
        try:
            validate(cfg)
            _check_paths(cfg)
            _check_executor(cfg, executors)
            if extra_check is not None:
                extra_check(cfg)
        except ConfigError as err:
            raise UsageError(_as_typed(err, combo)) from err
    GlobalHydra.instance().clear()
    _check_run_dir(config_name, overrides, combos[0], writes_run_dir)
    return cfg


HYDRA_PATHS = ("hydra.run.dir", "hydra.sweep.dir", "hydra.sweep.subdir")
SCHEMA_PATHS = tuple(key for key, f, _ in leaf_fields(StudyConfig) if any(r.path for r in rules_of(f)))


def quoted(args: list[str]) -> list[str]:
    """The command line with each value quoted that Hydra's override grammar reads only quoted: one with
    letters outside ASCII, or a path (a run or cache directory, a setting file) with signs such as
    `#`, `(` or `=`. Values that parse as they are, sweeps included, are left alone."""
    parser = OverridesParser.create()
    out = []
    for arg in args:
        key, sep, value = arg.partition("=")
        name = key.lstrip("+~")
        if arg.startswith("-") or not sep or (value.isascii() and name not in HYDRA_PATHS + SCHEMA_PATHS):
            out.append(arg)
            continue
        try:
            parser.parse_override(arg)
            out.append(arg)
            continue
        except Exception:  # hydra's OverrideParseException: try the value quoted
            pass
        quote = next((q for q in ("'", '"') if q not in value), None)
        out.append(f"{key}={quote}{value}{quote}" if quote else arg)
    return out


def run(config_name: str, task: Callable[[DictConfig], object],
        extra_check: Callable[[object], None] | None = None, writes_run_dir: bool = True,
        about: Callable[[object], str] | None = None, default_flag: str | None = None) -> None:
    """Validate the command line, then run `task` under `hydra.main` (run dirs, multirun). `--help`
    prints `about(the default config)`; with `default_flag`, a command line without overrides prints it
    too and exits 2 unless the flag asks for the default run (a long study is never started by accident)."""
    typed = sys.argv[1:]
    args = quoted(typed)
    cfg = None
    try:
        if "-h" in args or "--help" in args:
            print(help_text(config_name, about))
            sys.exit(0)
        if default_flag is not None and default_flag in args:
            args.remove(default_flag)
        elif default_flag is not None and not _user_overrides(args):
            print(help_text(config_name, about))
            raise UsageError(f"no overrides: give the study's (e.g. grid=smoke) or {default_flag} to run the "
                             "default study above")
        cfg = check(config_name, args, extra_check, writes_run_dir)
        register_schemas()
        sys.argv[1:] = args
        with executor_session():  # one Dask cluster for the whole command
            hydra.main(config_path=CONF_DIR, config_name=config_name, version_base="1.3")(task)()
    except UsageError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt as err:
        print(interrupted_line(err, getattr(cfg, "cache_dir", None), typed), file=sys.stderr)
        sys.exit(130)


def help_text(config_name: str, about: Callable[[object], str] | None) -> str:
    """What `--help` prints: the entry point's own text (computed on its default config), then how to
    see and change the config."""
    cfg = OmegaConf.to_object(compose_config(config_name, []))
    GlobalHydra.instance().clear()
    own = about(cfg) if about is not None else ""
    return (f"{own}\n\nEvery number is an override key=value of conf/{config_name}.yaml and its groups "
            "(docs/sweep.md);\nbad input is one line and exit status 2, before anything runs.\n"
            "  --cfg job      print the composed config (with overrides: what would run)\n"
            "  --hydra-help   Hydra's own options (multirun -m, run directories)")


def interrupted_line(err: KeyboardInterrupt, cache_dir: str | None, args: list[str]) -> str:
    """Ctrl-C is a request, not a crash: one line saying what is kept and the command (`args` as typed)
    that resumes."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    module = spec.name.removesuffix(".__main__") if spec is not None else "pipeline"
    exe = os.path.relpath(sys.executable)
    again = shlex.join([exe if not exe.startswith("..") else Path(sys.executable).name, "-m", module, *args])
    if cache_dir is None and not str(err):
        return f"interrupted: nothing was stored; run it again with: {again}"
    kept = str(err) or f"every finished stage and simulated chunk is stored in cache_dir={cache_dir}"
    return f"interrupted: {kept}; the same command resumes from there: {again}"


def engine_sim(engine: str) -> SimConfig:
    """`conf/sim/<engine>.yaml` on the typed schema: an engine's own settings, for runs in other engines."""
    merged = OmegaConf.merge(OmegaConf.structured(SimConfig), OmegaConf.load(Path(CONF_DIR) / "sim" / f"{engine}.yaml"))
    return OmegaConf.to_object(merged)


def engine_specs(cfg: JumpConfig, engines: Iterable[object]) -> dict[str, RunSpec]:
    """Each engine's run of `cfg` with that engine's own settings, at cfg's timestep (no design)."""
    return {str(e): run_spec(dataclasses.replace(cfg, sim=dataclasses.replace(engine_sim(str(e)), dt=cfg.sim.dt)))
            .sweep_key() for e in engines}


def merge_setting(cfg: object, path: str | Path, key: str) -> object:
    """`cfg` with a setting file (a best.yaml, `# @package _global_`) merged onto it; validated. The file
    is named by the option `key` that gave it, in the error."""
    try:
        new = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cfg), OmegaConf.load(path)))
        validate(new)
    except (OmegaConfBaseException, ValueError, OSError, yaml.YAMLError) as err:
        raise UsageError(f"{key}={path}: {one_line(err)}") from err
    return new
