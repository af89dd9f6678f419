"""Hydra's and OmegaConf's errors as one line naming the key and the value the user typed, and the line
Ctrl-C leaves."""

from __future__ import annotations

import itertools
import os
import re
import shlex
import sys
from pathlib import Path

import yaml

from pipeline.cli.keys import schema_reason
from pipeline.config import ConfigError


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
    twice = re.match(r"([\w/]+) appears more than once in the final defaults list", lines[0])
    if twice:  # `+group=x` on a config whose defaults already choose that group
        key, group = twice.group(1).replace("/", "."), twice.group(1)
        reason = f"this config's defaults already choose {group}: choose another without the +, {group}=<name>"
    return f"{key}: {reason}" if key else reason


def with_value(message: str, combo: list[str]) -> str:
    """`key: rule` -> `key=value: rule` when an override typed that key or one below it (Hydra names only the
    key)."""
    key, sep, rule = message.partition(": ")
    if sep and "=" not in key:
        for text in combo:
            typed = text.split("=", 1)[0].lstrip("+~")
            if (typed == key or typed.startswith(f"{key}.")) and "=" in text:
                return f"{text.lstrip('+~')}: {rule}"
    return message


def as_typed(err: ConfigError, combo: list[str]) -> str:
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
