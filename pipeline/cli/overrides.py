"""A command line's overrides: which arguments they are, the plain runs a multirun sweep expands to, keys no
schema declares, and the quoting Hydra's grammar needs."""

from __future__ import annotations

import dataclasses
import itertools
import math

from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from pipeline.cli.keys import section_keys, unknown_key
from pipeline.cli.messages import UsageError, one_line
from pipeline.config import StudyConfig
from pipeline.config.rules import leaf_fields, rules_of

MAX_CHECKED_COMBINATIONS = 256


HYDRA_VALUED_FLAGS = ("--cfg", "-c", "--package", "-p", "--config-path", "-cp", "--config-name", "-cn",
                      "--config-dir", "-cd", "--experimental-rerun")  # Hydra's flags that take the next argument


def override_args(args: list[str]) -> list[str]:
    """The overrides among the command-line arguments: not flags, not the values of Hydra's flags."""
    return [a for i, a in enumerate(args) if not a.startswith("-") and not (i and args[i - 1] in HYDRA_VALUED_FLAGS)]


def user_overrides(args: list[str]) -> list[str]:
    """The config's overrides among the command-line arguments (not hydra's own)."""
    keep = []
    for arg in override_args(args):
        key = arg.split("=", 1)[0].lstrip("+~")
        if key.startswith("hydra.") or key.startswith("hydra/") or key == "hydra":
            continue
        keep.append(arg)
    return keep


def combinations(overrides: list[str], multirun: bool = True) -> list[list[str]]:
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


def reject_unknown(cfg: DictConfig, combo: list[str]) -> None:
    extra = unknown_keys(cfg)
    if extra:
        key = extra[0]
        parent = key.rpartition(".")[0]
        schema = (OmegaConf.select(cfg, parent) if parent else cfg)._metadata.object_type
        raise UsageError(f"{_override_for(key, combo)}: {unknown_key(key, section_keys(schema))}")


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
