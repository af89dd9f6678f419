"""Generated from the schema: every leaf key of every config group refuses a value of the wrong type and a
value that breaks its rules, through the real check of the command line, with one line naming that key.
A key declared tomorrow is covered without a new case; a key declared without rules fails here."""

from __future__ import annotations

import collections
import concurrent.futures
import dataclasses
import math
import os
import subprocess
import sys
import types
import typing
from enum import Enum
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.cli import UsageError, check, compose_config
from pipeline.config import (
    BuildConfig,
    OneJumpConfig,
    OptimizeStudyConfig,
    PipelineConfig,
    ProcedureStudyConfig,
    StudyConfig,
)
from pipeline.config.rules import NO_COUNTEREXAMPLE, dict_groups, leaf_fields, rules_of

ROOT = Path(__file__).resolve().parents[1]
# the smallest entry point's config that holds a key (the calibration's holds the studies' groups; the
# design procedure's and the search's their own)
CONFIGS = ((OneJumpConfig, "jump"), (PipelineConfig, "pipeline"), (StudyConfig, "calibrate"),
           (ProcedureStudyConfig, "design"), (OptimizeStudyConfig, "optimize"), (BuildConfig, "build"))
ENTRY_CONFIG = {"design": "procedure"}  # an entry point whose config file is named otherwise


def config_of(key: str) -> str:
    return next(name for schema, name in CONFIGS if key.split(".")[0] in {f.name for f in dataclasses.fields(schema)})


def leaves() -> list[tuple[str, dataclasses.Field, type]]:
    """Every leaf key of every entry point's schema, the entries of dict groups (`unknowns.<name>.<field>`,
    `search.<name>.<field>`) at the first entry the default config holds."""
    found: dict[str, tuple[str, dataclasses.Field, type]] = {}
    for schema, _ in CONFIGS:
        for leaf in leaf_fields(schema):
            found.setdefault(leaf[0], leaf)
        for key, entry in dict_groups(schema):
            name = next(iter(compose_config(file_of(config_of(key)), [])[key]))
            for leaf in leaf_fields(entry, f"{key}.{name}."):
                found.setdefault(leaf[0], leaf)
    return list(found.values())


def file_of(config: str) -> str:
    return ENTRY_CONFIG.get(config, config)


def plain(hint: object) -> object:
    """The type under an `X | None`."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return next(a for a in typing.get_args(hint) if a is not type(None))
    return hint


def wrong_type(hint: object) -> str:
    """An override value no field of this type accepts."""
    hint = plain(hint)
    if hint is bool:
        return "maybe"
    if hint is int:
        return "1.5"
    if hint is float:
        return "abc"
    if hint is str:
        return "[1,2]"
    if isinstance(hint, type) and issubclass(hint, Enum):
        return "no-such-name"
    assert typing.get_origin(hint) is list, hint
    return "abc"


def typed(value: object) -> str:
    """A value as it is typed on the command line."""
    if isinstance(value, Enum):
        return typed(value.value)
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, str):
        return value or "''"
    if isinstance(value, list | tuple):
        return "[" + ",".join(typed(v) for v in value) + "]"
    return str(value)


def cases() -> list[tuple[str, str, str, str]]:
    """(config, key, kind, override): one value of the wrong type per leaf ("type"), one breaking each rule
    that has a counterexample ("rule"; a rule with none admits every value of the field's type: free text,
    flags, choices the type already restricts) and, for a range with two ends, one below its lower end."""
    out = []
    for key, f, owner in leaves():
        hint = typing.get_type_hints(owner)[f.name]
        out.append((file_of(config_of(key)), key, "type", f"{key}={wrong_type(hint)}"))
        out.extend((file_of(config_of(key)), key, "rule", f"{key}={typed(bad)}") for r in rules_of(f)
                   for bad in (r.counterexample, r.below) if bad is not NO_COUNTEREXAMPLE)
    return out


LEAVES = leaves()
CASES = cases()


def base(config: str, tmp: Path) -> list[str]:
    """Where a run would write, should a bad value pass: nothing of the checkout is touched."""
    if config == "jump":
        return []
    run_dir = [f"hydra.run.dir={tmp / 'out'}"]
    return run_dir if config in ("optimize", "build") else [f"cache_dir={tmp / 'cache'}", *run_dir]


def group(key: str) -> str:
    return key.split(".")[0] if "." in key else "(top level)"


def by_cost(cases: list[tuple[str, str, str, str]]) -> list:
    """Each case is a composition (a fifth of a second): the first case of each kind (wrong type, broken rule) in
    each group of each entry point runs in `make test`, every other case with the slow checks."""
    seen: set[tuple[str, str, str]] = set()
    params = []
    for case in cases:
        config, key, kind, override = case
        where = (config, group(key), kind)
        params.append(pytest.param(*case, id=override, marks=[pytest.mark.slow] if where in seen else []))
        seen.add(where)
    return params


@pytest.mark.parametrize(("config", "key", "kind", "override"), by_cost(CASES))
def test_every_key_refuses_a_bad_value_in_one_line_naming_it(config, key, kind, override, tmp_path):
    with pytest.raises(UsageError) as err:
        check(config, [*base(config, tmp_path), override], writes_run_dir=config != "jump")
    message = str(err.value)
    assert message.startswith(f"{override}: ") and "\n" not in message, message
    assert not list(tmp_path.iterdir())


def test_every_leaf_key_carries_rules_and_every_rule_can_be_broken():
    """A key without rules, or a rule the generated cases cannot break, fails here (free() declares a key
    whose type alone restricts it)."""
    unruled = [key for key, f, _ in leaves() if not rules_of(f)]
    assert not unruled, f"keys without rules (declare them with checked(default, rule...)): {unruled}"
    unbreakable = [key for key, f, _ in leaves() for r in rules_of(f)
                   if r.counterexample is NO_COUNTEREXAMPLE and (r.condition or r.says)]
    assert not unbreakable, f"rules without a counterexample: {unbreakable}"


def ranged() -> list[tuple[str, str, float, bool]]:
    """(config, key, end, kept) of every end of every ranged key (a list's ends are its elements')."""
    return [(file_of(config_of(key)), key, end, kept) for key, f, _ in LEAVES for r in rules_of(f)
            for end, kept in r.ends]


def test_every_range_keeps_its_closed_ends_and_refuses_its_open_ones_and_beyond():
    """Each end of each range as its condition words it (">= 0", "in (0, 1]"): kept or refused, and the
    nearest numbers on either side of it kept inside and refused outside."""
    ends = ranged()
    assert len(ends) > 100
    for _, key, end, kept in ends:
        rule = next(r for r in rules_of(field_of(key)) if (end, kept) in r.ends)
        lower = (end, kept) == rule.ends[0]
        inside, outside = (math.nextafter(end, math.inf if lower else -math.inf),
                           math.nextafter(end, -math.inf if lower else math.inf))
        assert (rule.ok(end), rule.ok(inside), rule.ok(outside)) == (kept, True, False), (key, end, rule.condition)


# closed ends that a rule between keys refuses with the rest of the default config
BETWEEN_KEYS = {"robot.lever": "0 mm: the default wire end P3a lies 15 mm off the foot, beyond it",
                "grid.max_designs": "1: below the paper grid's 194,481 designs",
                "optimize.final_seed": "0: robust.seed is 0 too, the re-runs would be the search's members"}


@pytest.mark.parametrize("config", sorted({c for c, key, _, kept in ranged() if kept and key not in BETWEEN_KEYS}))
def test_the_closed_ends_pass_the_real_check(config, tmp_path):
    """Every closed end of the entry point's ranged keys at once (its bounds themselves, not a value near
    them) passes the command line's check (an entry point whose own keys have only open ends has no case)."""
    overrides = [f"{key}={typed(end)}" for c, key, end, kept in ranged()
                 if c == config and kept and key not in BETWEEN_KEYS]
    check(config, [*base(config, tmp_path), *overrides], writes_run_dir=config != "jump")


def field_of(key: str) -> dataclasses.Field:
    return next(f for k, f, _ in LEAVES if k == key)


def coverage() -> dict[str, tuple[int, int, int]]:
    """Per group (a key's first part; top-level keys as `(top level)`): keys, wrong-type cases, rule cases."""
    keys = collections.Counter(group(key) for key, _, _ in leaves())
    kinds = collections.Counter((group(key), kind) for _, key, kind, _ in CASES)
    return {g: (n, kinds[g, "type"], kinds[g, "rule"]) for g, n in keys.items()}


def test_coverage_per_group_is_reported_and_complete(capsys):
    table = coverage()
    with capsys.disabled():
        print("\nschema coverage (group: keys, wrong-type cases, rule cases)")
        for name, (n, wrong, broken) in table.items():
            print(f"  {name}: {n}, {wrong}, {broken}")
        print(f"  all: {sum(v[0] for v in table.values())} keys, {len(CASES)} cases")
    assert set(table) >= {"robot", "sim", "robust", "calibrate", "sensitivity", "compare", "unknowns", "frame",
                          "procedure", "search", "optimize"}
    assert all(n == wrong for n, wrong, _ in table.values())  # every key has its wrong-type case


# A handful of the generated cases as real processes: exit status 2, exactly one line on stderr.
PROCESSES = [("pipeline.jump", "sim.dt=abc"), ("pipeline", "robust.p_min=3"),
             ("pipeline.compare", "compare.dts=[1.02]"), ("pipeline.calibrate", "calibrate.trials=0"),
             ("pipeline.sensitivity", "sensitivity.levels=3"), ("pipeline.calibrate", "unknowns.friction.low=inf")]


def test_generated_cases_as_processes_exit_2_with_one_line(tmp_path):
    assert all(any(o == override for *_, o in CASES) for _, override in PROCESSES)

    def attempt(k: int) -> subprocess.CompletedProcess:
        module, override = PROCESSES[k]
        where = tmp_path / str(k)
        where.mkdir()
        args = [override] if module == "pipeline.jump" else [*base("pipeline", where), override]
        return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, cwd=where,
                              timeout=120, env={**os.environ, "PYTHONPATH": str(ROOT)})

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(attempt, range(len(PROCESSES))))
    for (module, override), result in zip(PROCESSES, results, strict=True):
        assert result.returncode == 2, (module, override, result.stderr[-2000:])
        assert result.stderr.splitlines() == [result.stderr.strip()], (module, result.stderr)
        assert result.stderr.startswith(f"error: {override}: ") and not result.stdout, (module, result.stderr)
    assert not list(tmp_path.glob("*/*/"))  # nothing was created


# the entry points' configs: the files of conf/ with a defaults list (conf/measured.yaml is a table of records)
ENTRY_FILES = sorted(p.stem for p in (ROOT / "conf").glob("*.yaml") if "\ndefaults:" in f"\n{p.read_text()}")


@pytest.mark.parametrize("name", ENTRY_FILES)
def test_each_entry_config_composes_with_its_own_schema_alone_in_the_store(name):
    """Composing stores only the schema SCHEMA_OF names (Hydra copies the whole store per composition): a
    wrong or missing row would fail here, not at a user's command line."""
    from hydra.core.config_store import ConfigStore

    from pipeline.config.root import SCHEMA_OF, SCHEMAS

    assert name in SCHEMA_OF, f"conf/{name}.yaml has no row in SCHEMA_OF"
    composed = compose_config(name, [])
    stored = {f"{s}.yaml" for s in SCHEMAS} & set(ConfigStore.instance().repo)
    assert stored == {f"{SCHEMA_OF[name]}.yaml"} and OmegaConf.get_type(composed) is SCHEMAS[SCHEMA_OF[name]]
