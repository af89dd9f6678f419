"""Hydra entry points that turn bad input into one readable line and exit status 2.

Hydra reports composition errors (unknown key, wrong type, missing group option) with a multi-line
message and exit status 1, and our physical rules (`config.validate`) run only inside the task. So
before handing control to `hydra.main`, every entry point composes the same overrides once (each
combination of a multirun sweep) and validates the result; anything wrong is reported as
`error: <key>=<value>: <rule>` on stderr.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Callable
from pathlib import Path

import hydra
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline.config import ConfigError, register_schemas, validate

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")
MAX_CHECKED_COMBINATIONS = 256


class UsageError(Exception):
    """Input the user can fix; reported as one line, exit status 2."""


def one_line(err: BaseException) -> str:
    """Hydra's and OmegaConf's messages span lines and hide the reason in `__cause__`
    ('Could not override ...' caused by "Key 'foo' not in 'SimConfig'  full_key: sim.foo"); keep
    what names the key, the value and the rule."""
    texts = [str(err)]
    if err.__cause__ is not None:
        texts.append(str(err.__cause__))
    lines = [line.strip() for text in texts for line in text.splitlines() if line.strip()]
    if not lines:
        return type(err).__name__
    key = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("full_key:")), "")
    cause = [line.strip() for line in str(err.__cause__ or "").splitlines() if line.strip()]
    reason = next((line for line in lines if line.startswith(("Key '", "Value '"))), cause[0] if cause else lines[0])
    merging = "Error merging override "
    if lines[0].startswith(merging):  # names the override as typed: key and value
        key = lines[0][len(merging):]
    if "Available options" in str(err):
        after = lines[lines.index(next(x for x in lines if x.startswith("Available options"))) + 1:]
        choices = [x for x in itertools.takewhile(lambda x: not x.startswith("Config search path"), after)]
        reason = f"{lines[0]} (available: {', '.join(choices)})"
    return f"{key}: {reason}" if key else reason


def _user_overrides(args: list[str]) -> list[str]:
    """The config overrides among the command-line arguments (not flags, not hydra's own)."""
    keep = []
    for arg in args:
        if arg.startswith("-"):
            continue
        key = arg.split("=", 1)[0].lstrip("+~")
        if key.startswith("hydra.") or key.startswith("hydra/") or key == "hydra":
            continue
        keep.append(arg)
    return keep


def _combinations(overrides: list[str]) -> list[list[str]]:
    """Expand sweep overrides (a=1,2) into the plain override lists Hydra's multirun will run (all of
    them up to MAX_CHECKED_COMBINATIONS, else a set that holds every swept value at least once)."""
    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except Exception as err:  # hydra raises its own OverrideParseException
        raise UsageError(one_line(err)) from err
    choices = []
    for override, text in zip(parsed, overrides, strict=True):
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


def compose_config(config_name: str, overrides: list[str]) -> DictConfig:
    """Compose `conf/<config_name>.yaml` with overrides, outside of any Hydra run (tests use it)."""
    register_schemas()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name, overrides=overrides)


def check(config_name: str, overrides: list[str], extra_check: Callable[[object], None] | None = None) -> None:
    """Raise UsageError (one line) if any combination of the overrides is not a valid config."""
    for combo in _combinations(_user_overrides(overrides)):
        try:
            cfg = OmegaConf.to_object(compose_config(config_name, combo))
        except (OmegaConfBaseException, hydra.errors.HydraException, ValueError) as err:
            raise UsageError(one_line(err)) from err
        try:
            validate(cfg)
            if extra_check is not None:
                extra_check(cfg)
        except ConfigError as err:
            raise UsageError(str(err)) from err
    GlobalHydra.instance().clear()


def run(config_name: str, task: Callable[[DictConfig], object],
        extra_check: Callable[[object], None] | None = None) -> None:
    """Validate the command line, then run `task` under `hydra.main` (run dirs, multirun)."""
    try:
        check(config_name, sys.argv[1:], extra_check)
    except UsageError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    register_schemas()
    hydra.main(config_path=CONF_DIR, config_name=config_name, version_base="1.3")(task)()
