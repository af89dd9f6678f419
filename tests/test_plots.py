"""The report's figures on a smoke-grid table (no simulation): every plot writes a PNG whatever the number of
clusters, and the design-space field is the per-pixel maximum it says it is."""

from __future__ import annotations

from itertools import product

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf
from PIL import Image

from pipeline.cli import compose_config
from pipeline.outputs.figures import study as plots

PARAMETERS = ("x_h", "y_h", "x_k", "y_k")


@pytest.fixture(scope="module")
def smoke() -> tuple[pd.DataFrame, dict]:
    """The 81 smoke-grid designs with made-up outcomes: heights from the coordinates, a few successes,
    one degenerate design and one NaN height."""
    cfg = OmegaConf.to_object(compose_config("pipeline", ["grid=smoke"]))
    axes = [np.arange(lo, hi + 1e-9, cfg.grid.step) for lo, hi in (getattr(cfg.grid, p) for p in PARAMETERS)]
    table = pd.DataFrame(np.array(list(product(*axes))), columns=list(PARAMETERS))
    table.insert(0, "design_id", np.arange(len(table)))
    table["height"] = 150.0 + table["x_h"] * 3 + (table["y_h"] + 125) * 2 - table["x_k"] + (table["y_k"] + 239)
    table["category"] = np.where(table["height"] > 240, "success", "too_low")
    table.loc[0, "category"] = "degenerate_geometry"
    table.loc[1, "height"] = np.nan
    bounds = {p: (getattr(cfg.grid, p)[0] - 1, getattr(cfg.grid, p)[1] + 1) for p in PARAMETERS}
    return table, bounds


def labels_for(successes: pd.DataFrame, n_clusters: int) -> pd.DataFrame:
    return pd.DataFrame({"design_id": successes["design_id"],
                         "cluster": np.arange(len(successes)) % n_clusters + 1 if n_clusters else []})


def assert_png(path) -> None:
    with Image.open(path) as image:
        assert image.format == "PNG" and image.width > 600 and image.height > 300


@pytest.mark.parametrize("n_clusters", [0, 1, 3])
def test_plots_write_pngs_for_any_number_of_clusters(smoke, tmp_path, n_clusters):
    table, bounds = smoke
    successes = table[table["category"] == "success"].iloc[: 5 if n_clusters else 0]
    labels = labels_for(successes, n_clusters)
    assert_png(plots.pairwise_scatter(tmp_path / "pairwise.png", successes, labels, bounds))
    outcomes = table.assign(category=np.where(table["design_id"].isin(successes["design_id"]), "success",
                                              table["category"].where(table["category"] != "success", "too_low")))
    assert_png(plots.field_map(tmp_path / "height.png", outcomes, "height", "jump height [mm]", level=200.0,
                               labels=labels))
    assert not list(tmp_path.glob("*.tmp*"))


def test_field_slice_is_the_max_over_the_other_coordinates(smoke):
    table, _ = smoke
    assert len(table) == 81
    grid = plots.field_slice(table, "height", "x_h", "y_h")
    assert list(grid.columns) == sorted(table["x_h"].unique()) and list(grid.index) == sorted(table["y_h"].unique())
    simulated = table[table["category"] != "degenerate_geometry"]
    for (x, y), group in simulated.groupby(["x_h", "y_h"]):
        assert grid.loc[y, x] == group["height"].max()  # NaN heights skipped, not propagated


def test_field_slice_leaves_cells_without_a_value_empty(smoke):
    table, _ = smoke
    corner = (table["x_h"] == 0) & (table["y_h"] == -125)
    blank = table.assign(height=table["height"].where(~corner))
    grid = plots.field_slice(blank, "height", "x_h", "y_h")
    assert np.isnan(grid.loc[-125.0, 0.0]) and np.isfinite(grid.drop(index=-125.0).to_numpy()).all()


def test_field_map_takes_any_column(smoke, tmp_path):
    """A probability (p_success, later) is drawn the same way, on a fixed 0-1 scale; all-NaN is drawn blank."""
    table, _ = smoke
    table = table.assign(p_success=np.linspace(0, 1, len(table)), empty=np.nan)
    assert_png(plots.field_map(tmp_path / "p.png", table, "p_success", "P(success)", cmap="magma", level=0.5,
                               vmin=0.0, vmax=1.0))
    assert_png(plots.field_map(tmp_path / "nan.png", table, "empty", "nothing"))
