"""The options of the entry points that take paths rather than overrides (`pipeline.robust`,
`pipeline.replay_design`, `pipeline.view`): argparse whose errors are one line (`error: NAME=value: rule`,
exit status 2, no usage block), and option types that check a value before any work, with the schema's
own rules where an option stands for a config key."""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable
from pathlib import Path

from pipeline.cli.checks import unusable_dir
from pipeline.config.rules import rules_of

TYPED = "="  # an option type's message starts with it: argparse then prefixes only the option's name


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors; `--help` prints `about`, the arguments, then `more` (cost, examples)
    as written."""

    def __init__(self, prog: str, about: str, more: str):
        super().__init__(prog=prog, description=about, epilog=more,
                         formatter_class=argparse.RawDescriptionHelpFormatter)

    def error(self, message: str) -> None:
        name, sep, rest = message.removeprefix("argument ").partition(": ")
        said = f"{name}{rest}" if sep and rest.startswith(TYPED) else message
        usage = " ".join(self.format_usage().split()).removeprefix("usage: ")
        self.exit(2, f"error: {said} (usage: {usage}; --help says more)\n")


def bad(value: str, rule: str) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(f"{TYPED}{value}: {rule}")


def run_dir(text: str) -> Path:
    """A finished sweep's run directory (its contents are read by `pipeline.cli.rundir`)."""
    path = Path(text)
    if not path.exists():
        raise bad(text, "no such run directory" + ("" if path.is_absolute() else f" ({path.resolve()})"))
    if not path.is_dir():
        raise bad(text, "is a file, not a run directory")
    return path


def design_id(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise bad(text, "must be a design_id: a whole number >= 0 (a row of the run's outcomes.parquet)")
    return value


def out_file(suffix: str) -> Callable[[str], Path]:
    """A file to write, ending in `suffix`, whose directory exists or can be made and written in."""
    def parse(text: str) -> Path:
        path = Path(text)
        if path.suffix != suffix:
            raise bad(text, f"must end in {suffix}")
        if path.is_dir():
            raise bad(text, "is a directory")
        problem = unusable_dir(path.parent)
        if problem is not None:
            raise bad(text, f"its directory {path.parent}: {problem}")
        return path
    return parse


def config_value(schema: type, name: str, parse: Callable[[str], object], what: str) -> Callable[[str], object]:
    """An option that stands for the config key `name` of `schema`: parsed by `parse` (`what` it takes),
    then held to the rules that key carries, so the option and the key refuse the same values."""
    field = next(f for f in dataclasses.fields(schema) if f.name == name)

    def check(text: str) -> object:
        try:
            value = parse(text)
        except ValueError:
            raise bad(text, f"must be {what}") from None
        broken = next((r for r in rules_of(field) if not r.ok(value)), None)
        if broken is not None:
            raise bad(text, broken.text)
        return value
    return check


def numbers(text: str) -> list[float]:
    """A comma-separated list of numbers."""
    return [float(v) for v in text.split(",")]
