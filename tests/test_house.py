"""The house rules that a reader relies on and a grep can check: short module docstrings, no dates or issue
numbers in the code and the configs (measurements live in docs/), no folder holding most of the package,
and every benchmark run by `make bench`."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "pipeline").rglob("*.py"))
DIARY = re.compile(r"\b(20\d\d-\d\d-\d\d|issue\s*#?\d+|session\s*\d+|this week|yesterday)\b", re.I)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_module_docstrings_fit_twelve_lines(path):
    doc = ast.get_docstring(ast.parse(path.read_text()), clean=False)
    assert doc is not None, "every module says what it holds"
    assert len(doc.splitlines()) <= 12


def test_no_dates_or_issue_numbers_in_code_or_configs():
    files = [*SOURCES, *sorted((ROOT / "conf").rglob("*.yaml"))]
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in files for i, line in enumerate(p.read_text().splitlines(), 1)
            if DIARY.search(line)]
    assert not hits


def test_no_folder_holds_more_than_30_percent_of_the_package():
    """`pipeline/studies/` holds one package per study, each a folder of its own here."""
    lines: dict[str, int] = {}
    for path in SOURCES:
        parts = path.relative_to(ROOT / "pipeline").parts
        if parts[0] == "studies" and len(parts) > 2:
            key = f"studies/{parts[1]}"
        else:
            key = parts[0] if len(parts) > 1 else "(top level)"
        lines[key] = lines.get(key, 0) + len(path.read_text().splitlines())
    total = sum(lines.values())
    assert max(lines.values()) <= 0.3 * total, {k: round(v / total, 3) for k, v in lines.items()}


def test_make_bench_runs_every_benchmark():
    makefile = (ROOT / "Makefile").read_text()
    bench = makefile[makefile.index("\nbench:"):].split("\n\n", 1)[0]
    scripts = {p.name for p in (ROOT / "benchmarks").glob("*.py") if p.name not in ("helpers.py", "__init__.py")}
    assert scripts and {s for s in scripts if f"benchmarks/{s}" not in bench} == set()
