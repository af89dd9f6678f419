"""The rules a config value must keep, declared on the schema's fields (`checked`), and the walk that
applies them: every leaf field carries its rules, so a new key gets its check where it is declared.
A group's rules between fields are its dataclass's `validate()` method, run after the field rules."""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

NO_COUNTEREXAMPLE = object()  # a rule that every value of the right type keeps (a flag, free text)


class ConfigError(ValueError):
    """A configuration value that breaks a rule; the message is `key=value: rule`, one line. A rule between
    fields is worded once per key it involves (`wordings`: key, value as shown, rule), so the error can
    name the key the user typed."""

    def __init__(self, message: str, wordings: Sequence[tuple[str, str, str]] = ()):
        super().__init__(message)
        self.wordings = list(wordings)


def require(ok: bool, key: str, value: object, rule: str, also: Sequence[tuple[str, object, str]] = ()) -> None:
    """Raise ConfigError `key=value: rule` unless ok; `also`: the same broken rule as (key, value, rule)
    of each other key it involves."""
    if not ok:
        wordings = [(k, shown(v), r) for k, v, r in ((key, value, rule), *also)]
        raise ConfigError(f"{key}={wordings[0][1]}: {rule}", wordings)


def shown(value: object) -> str:
    """A value as the user typed it, near enough: lists as [a, b], enums by their value."""
    if isinstance(value, Enum):
        return str(value.value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class Rule:
    """`ok(value)` must hold; `condition` says what the value must be ("> 0 mm", "in [0, 1]");
    `counterexample` is a value of the field's type that breaks it (the schema's generated test types
    it), or NO_COUNTEREXAMPLE; a range's `ends` are (value, kept) at each end it has, and `below` breaks
    it below its lower end where `counterexample` breaks it above the upper one."""

    condition: str
    ok: Callable[[Any], bool]
    counterexample: Any = NO_COUNTEREXAMPLE
    says: str = ""  # the whole rule in words, where "must be <condition>" does not fit
    path: str = ""  # "file" (read) or "dir" (written): the entry points check it on disk before any work
    ends: tuple[tuple[float, bool], ...] = ()
    below: Any = NO_COUNTEREXAMPLE

    @property
    def text(self) -> str:
        return self.says or (f"must be {self.condition}" if self.condition else "")


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def finite() -> Rule:
    return Rule("a finite number", _finite, math.inf)


def greater(bound: float, unit: str = "") -> Rule:
    return Rule(f"> {bound:g}{unit}", lambda v: _finite(v) and v > bound, bound, ends=((bound, False),))


def at_least(bound: float, unit: str = "") -> Rule:
    return Rule(f">= {bound:g}{unit}", lambda v: _finite(v) and v >= bound, bound - 1, ends=((bound, True),))


def between(lo: float, hi: float, unit: str = "", lo_open: bool = False, hi_open: bool = False) -> Rule:
    """lo <= v <= hi, either end open if asked."""
    condition = f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{unit}"

    def ok(v: Any) -> bool:
        return _finite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)

    return Rule(condition, ok, hi + abs(hi - lo) + 1, ends=((lo, not lo_open), (hi, not hi_open)),
                below=lo - abs(hi - lo) - 1)


def even(bound: int) -> Rule:
    return Rule(f"an even number >= {bound}", lambda v: _finite(v) and v >= bound and v % 2 == 0, bound + 1,
                below=bound - 2)


def not_zero() -> Rule:
    return Rule(">= 1 or negative (counted back from all cores)", lambda v: _finite(v) and v != 0, 0)


def one_of(choices: Sequence[str]) -> Rule:
    return Rule(f"one of {', '.join(choices)}", lambda v: v in choices, "no-such-name")


def text() -> Rule:
    return Rule("a non-empty text", lambda v: isinstance(v, str) and bool(v.strip()), "")


def file_name() -> Rule:
    """A name for a file in the run directory, no directory part."""
    return Rule("a file name without a directory",
                lambda v: isinstance(v, str) and bool(v.strip()) and "/" not in v and v not in (".", ".."), "sub/name")


def path(kind: str) -> Rule:
    """A path on disk: a "file" the run reads or a "dir" it writes in (checked on disk by `pipeline.cli`)."""
    return Rule(f"a path to a {'file' if kind == 'file' else 'directory'}", text().ok, "", path=kind)


def free() -> Rule:
    """Any value of the field's type (a flag, a choice the type already restricts, free text)."""
    return Rule("", lambda v: True)


def optional(rule: Rule) -> Rule:
    """`rule`, or null."""
    return Rule(f"{rule.condition} or null", lambda v: v is None or rule.ok(v), rule.counterexample,
                f"{rule.says} (or null)" if rule.says else "", rule.path, rule.ends, rule.below)


def items(rule: Rule, length: int | None = None, min_length: int = 0, distinct: bool = False,
          increasing: bool = False, what: str = "", example: Any = NO_COUNTEREXAMPLE) -> Rule:
    """A list whose every element keeps `rule`, with a length and order if asked; `example`: a valid
    element, for a counterexample (twice) where the elements themselves cannot break `rule`."""
    parts = []
    if length is not None:
        parts.append(f"must list {length} {what or 'values'}")
    elif min_length:
        parts.append(f"must list at least {min_length} {what or 'value'}{'s' if min_length > 1 else ''}")
    else:
        parts.append(f"must be a list of {what or 'values'}")
    if rule.condition:
        parts.append(f"each {rule.condition}")
    if distinct:
        parts.append("none twice")
    if increasing:
        parts.append("in increasing order")

    def ok(v: Any) -> bool:
        if not isinstance(v, list | tuple):
            return False
        values = list(v)
        return ((length is None or len(values) == length) and len(values) >= min_length
                and all(rule.ok(x) for x in values) and (not distinct or len(set(map(str, values))) == len(values))
                and (not increasing or all(a < b for a, b in zip(values, values[1:], strict=False))))

    if rule.counterexample is not NO_COUNTEREXAMPLE:
        bad = [rule.counterexample] * (length or max(min_length, 1))
    elif length or min_length:
        bad = []
    elif distinct and example is not NO_COUNTEREXAMPLE:
        bad = [example, example]
    else:
        bad = NO_COUNTEREXAMPLE
    below = NO_COUNTEREXAMPLE if rule.below is NO_COUNTEREXAMPLE else [rule.below] * (length or max(min_length, 1))
    return Rule("", ok, bad, ", ".join(parts), below=below)


def interval(rule: Rule | None = None) -> Rule:
    """[lo, hi] with lo <= hi, both keeping `rule` (default: finite)."""
    rule = rule or finite()
    return Rule("", lambda v: isinstance(v, list | tuple) and len(v) == 2 and rule.ok(v[0]) and rule.ok(v[1])
                and v[0] <= v[1], [1, 0], f"must be [lo, hi] with lo <= hi, each {rule.condition}")


def checked(default: Any = MISSING, *rules: Rule, factory: Callable[[], Any] | None = None) -> Any:
    """A dataclass field with its rules (metadata `rules`); `factory` for a mutable default."""
    metadata = {"rules": rules}
    if factory is not None:
        return field(default_factory=factory, metadata=metadata)
    return field(default=default, metadata=metadata)


def rules_of(f: dataclasses.Field) -> tuple[Rule, ...]:
    return tuple(f.metadata.get("rules", ()))


def field_at(node: Any, key: str) -> tuple[Any, dataclasses.Field, int | None]:
    """(the dataclass holding it, the field, the list index or None) of a dotted key such as `sim.dt` or
    `robot.stop_lower_deg.0`; KeyError if the key names no field of `node`."""
    *groups, last = key.split(".")
    index = None
    if last.isdigit() and groups:
        index, last = int(last), groups.pop()
    for name in groups:
        node = getattr(node, name, None)
    if not dataclasses.is_dataclass(node):
        raise KeyError(key)
    found = {f.name: f for f in dataclasses.fields(node)}
    if last not in found:
        raise KeyError(key)
    return node, found[last], index


def paths(node: Any, prefix: str = "") -> list[tuple[str, str, str]]:
    """(dotted key, value, "file" or "dir") of every path a config dataclass holds (unset ones left out)."""
    out = []
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        if dataclasses.is_dataclass(value):
            out.extend(paths(value, f"{prefix}{f.name}."))
        out.extend((f"{prefix}{f.name}", value, r.path) for r in rules_of(f) if r.path and value is not None)
    return out


def check_tree(node: Any, prefix: str = "") -> None:
    """Every field rule of a config dataclass and of the dataclasses (and dicts of them) it holds, then
    each one's `validate()`; the first broken rule raises ConfigError."""
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        key = f"{prefix}{f.name}"
        for rule in rules_of(f):
            require(rule.ok(value), key, value, rule.text)
        if dataclasses.is_dataclass(value):
            check_tree(value, f"{key}.")
        elif isinstance(value, dict):
            for name, item in value.items():
                if dataclasses.is_dataclass(item):
                    check_tree(item, f"{key}.{name}.")
    own = getattr(node, "validate", None)
    if callable(own):
        own(prefix)


def leaf_fields(schema: type, prefix: str = "") -> list[tuple[str, dataclasses.Field, type]]:
    """(dotted key, field, owning dataclass) of every leaf field below `schema` (nested dataclasses
    followed; dict-valued groups are not leaves: their entries, named by the user, are `dict_groups`)."""
    out = []
    hints = typing.get_type_hints(schema)
    for f in dataclasses.fields(schema):
        key = f"{prefix}{f.name}"
        inner = hints[f.name]
        if isinstance(inner, type) and dataclasses.is_dataclass(inner):
            out.extend(leaf_fields(inner, f"{key}."))
        elif typing.get_origin(inner) is not dict:
            out.append((key, f, schema))
    return out


def dict_groups(schema: type, prefix: str = "") -> list[tuple[str, type]]:
    """(dotted key, entry dataclass) of every dict-of-dataclass group below `schema` (`unknowns`)."""
    out = []
    hints = typing.get_type_hints(schema)
    for f in dataclasses.fields(schema):
        inner = hints[f.name]
        if isinstance(inner, type) and dataclasses.is_dataclass(inner):
            out.extend(dict_groups(inner, f"{prefix}{f.name}."))
        elif typing.get_origin(inner) is dict and dataclasses.is_dataclass(typing.get_args(inner)[1]):
            out.append((f"{prefix}{f.name}", typing.get_args(inner)[1]))
    return out
