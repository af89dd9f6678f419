"""The simulation core against reference tables written by the code before its restructuring
(tests/fixtures/make_reference.py): every outcome field of every design, bit for bit."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from pandas.testing import assert_frame_equal

from tests.fixtures.make_reference import CASES, reference_table

FIXTURES = Path(__file__).resolve().parent / "fixtures"


@pytest.mark.parametrize("name", list(CASES))
def test_outcomes_equal_the_reference(name: str) -> None:
    if name.startswith("mujoco"):
        pytest.importorskip("mujoco")
    if name.startswith("drake"):
        pytest.importorskip("pydrake")
    expected = pd.read_parquet(FIXTURES / f"reference_{name}.parquet")
    assert_frame_equal(reference_table(name), expected, check_exact=True)
