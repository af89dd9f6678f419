"""Schema errors in the user's words: an unknown key with the closest valid one, a section set to one value
with its keys; dotted config paths, never the schema's class names."""

from __future__ import annotations

import dataclasses
import difflib
import typing
from typing import Any

from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

SHOWN_KEYS = 12  # a section's keys listed when no key is close to the one typed


def section_keys(schema: Any, node: Any = None) -> list[str]:
    """The keys a section accepts: its dataclass schema's fields, else the keys the node holds."""
    if dataclasses.is_dataclass(schema):
        return [f.name for f in dataclasses.fields(schema)]
    return [str(k) for k in node] if isinstance(node, DictConfig) else []


def _listed(keys: list[str]) -> str:
    return ", ".join(keys[:SHOWN_KEYS]) + (", ..." if len(keys) > SHOWN_KEYS else "")


def unknown_key(full_key: str, keys: list[str]) -> str:
    """`robot.thigh has no key heigth (did you mean robot.thigh.height?)`, the section's keys if none is close."""
    parent, _, name = full_key.rpartition(".")
    where, at = (parent, f"{parent}.") if parent else ("the config", "")
    close = difflib.get_close_matches(name, keys, n=1, cutoff=0.75)
    if close:
        return f"{where} has no key {name} (did you mean {at}{close[0]}?)"
    return f"{where} has no key {name} (its keys: {_listed(keys)})"


def _field_schema(schema: Any, name: str | None) -> Any:
    """The dataclass a field of `schema` holds (or `schema` itself without a field name)."""
    if name is None or not dataclasses.is_dataclass(schema):
        return schema
    hint = typing.get_type_hints(schema).get(name)
    return hint if dataclasses.is_dataclass(hint) else None


def schema_reason(cause: BaseException | None) -> str | None:
    """OmegaConf's schema errors reworded with dotted paths (None: not one of them)."""
    if not isinstance(cause, OmegaConfBaseException) or not getattr(cause, "full_key", None):
        return None
    text, key, schema = str(cause), str(cause.full_key), getattr(cause, "object_type", None)
    if text.startswith("Key '") and " not in " in text:
        return unknown_key(key, section_keys(schema, getattr(cause, "parent_node", None)))
    if "is not a subclass of" in text or "Cannot merge DictConfig with" in text:
        section = _field_schema(schema, getattr(cause, "key", None))
        keys = section_keys(section)
        example = f": set one of them, e.g. {key}.{keys[0]}=..." if keys else ""
        return f"{key} is a section of keys ({_listed(keys)}), not one value{example}"
    if "is not a ListConfig, list or tuple" in text:
        return f"{key} is a list: write it in brackets, e.g. {key}=[...]"
    if "does not support deletion" in text:
        return f"{key} cannot be deleted: the schema needs it (set its value instead)"
    return None
