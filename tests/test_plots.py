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
from pipeline.outputs.palette import CATEGORY_COLORS, CLUSTER_COLORS, PAPER_MEAN, cluster_color
from pipeline.studies.sweep import figures as plots
from pipeline.studies.sweep.robust import figures as robust_plots

PARAMETERS = ("x_h", "y_h", "x_k", "y_k")
DISTINCT = 30  # CIE76 colour difference that reads as another colour (2.3 is just noticeable)


def lab(rgb: tuple[int, ...]) -> np.ndarray:
    """CIELAB (D65) of an sRGB colour (0-255)."""
    c = np.asarray(rgb[:3], dtype=float) / 255
    c = np.where(c > 0.04045, ((c + 0.055) / 1.055) ** 2.4, c / 12.92)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ c
    f = np.cbrt(xyz / [0.95047, 1.0, 1.08883])
    f = np.where(xyz / [0.95047, 1.0, 1.08883] > (6 / 29) ** 3, f, xyz / [0.95047, 1.0, 1.08883] / (3 * (6 / 29) ** 2)
                 + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def delta_e(a: tuple[int, ...], b: tuple[int, ...]) -> float:
    return float(np.linalg.norm(lab(a) - lab(b)))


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


# ----- colours ----------------------------------------------------------------------------------------------
def test_cluster_colours_are_not_category_colours():
    """A cluster never reads as an outcome (cluster 1 was the success green), the clusters differ from each
    other and from the paper's gold, and the figures draw the recordings' cluster colours."""
    assert delta_e((60, 180, 75), CATEGORY_COLORS["success"]) < DISTINCT  # the old cluster 1: the test can fail
    for k, colour in enumerate(CLUSTER_COLORS, start=1):
        assert min(delta_e(colour, c) for c in CATEGORY_COLORS.values()) >= DISTINCT, k
        assert delta_e(colour, PAPER_MEAN) >= DISTINCT, k
        assert plots.cluster_colour(k) == tuple(v / 255 for v in cluster_color(k))
    for i, a in enumerate(CLUSTER_COLORS):
        for b in CLUSTER_COLORS[i + 1:]:
            assert delta_e(a, b) >= DISTINCT, (a, b)


# ----- loci -------------------------------------------------------------------------------------------------
def drawn_points(ax) -> np.ndarray:
    """Every data point the axes draws: scatter offsets and line vertices."""
    parts = [c.get_offsets() for c in ax.collections if len(c.get_offsets())]
    parts += [line.get_xydata() for line in ax.lines]
    return np.concatenate([np.asarray(p, dtype=float).reshape(-1, 2) for p in parts])


def inside(ax, points: np.ndarray) -> bool:
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return bool(((points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0) & (points[:, 1] <= y1)).all())


def test_loci_show_every_marker_and_say_what_it_is(smoke):
    """The Eq. (4) loci of the coarse grid in MuJoCo lie hundreds of mm from the swept box: the axes still hold
    every marker, ray and success, and both panels have a legend naming each cluster."""
    table, bounds = smoke
    successes = table[table["category"] == "success"].iloc[:6]
    labels = labels_for(successes, 2)
    loci = {1: {"p1a": [np.array([-258.1, -16.8])],
                "p2a": [np.array([[11.5, -329.6], [132.7, -488.8]]), np.array([[11.5, -329.6], [-166.2, -237.9]])]},
            2: {"p1a": [], "p2a": [np.array([[11.5, -329.6], [93.9, -511.9]])]}}
    grid = {p: (table[p].min(), table[p].max()) for p in PARAMETERS}
    fig = plots.loci_figure(successes, labels, loci, grid)
    left, right = fig.axes[:2]
    for ax, part in ((left, "p1a"), (right, "p2a")):
        assert inside(ax, drawn_points(ax)), part
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any(t.startswith("cluster 1:") for t in texts) and any(t.startswith("cluster 2:") for t in texts)
        assert "the swept box" in texts
    assert inside(left, np.array([[-258.1, -16.8]])) and inside(right, np.array([[132.7, -488.8], [-166.2, -237.9]]))
    assert any("no P1a solution" in t.get_text() for t in left.get_legend().get_texts())  # cluster 2 has none
    empty = plots.loci_figure(successes.iloc[:0], labels.iloc[:0], {}, grid)
    assert any(t.get_text() == "no clusters, no loci" for t in empty.axes[0].texts)


# ----- robust figures ---------------------------------------------------------------------------------------
def luminance(rgb) -> float:
    c = np.asarray(rgb[:3], dtype=float)
    c = np.where(c <= 0.03928, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(c @ [0.2126, 0.7152, 0.0722])


def test_p_success_labels_read_against_their_box(smoke):
    """Each paper mean's name sits on its own box with WCAG contrast >= 4.5 (white on the gold stars was 1.4)."""
    from matplotlib.colors import to_rgba

    table, bounds = smoke
    ensemble = table.assign(p_success=np.linspace(0, 1, len(table)), p_low=0.0)
    fig = robust_plots.p_success_figure(ensemble, table, bounds, 0.8)
    for ax in fig.axes[:2]:  # the two maps (then their colour bars)
        names = [t for t in ax.texts if t.get_text().startswith("P")]
        assert [t.get_text() for t in names] == ["P1", "P2", "P3", "P4"]
        for t in names:
            box = t.get_bbox_patch()
            assert box is not None
            fg, bg = luminance(to_rgba(t.get_color())), luminance(box.get_facecolor())
            assert (max(fg, bg) + 0.05) / (min(fg, bg) + 0.05) >= 4.5, t.get_text()
    assert (luminance((1, 1, 1)) + 0.05) / (luminance(tuple(v / 255 for v in PAPER_MEAN)) + 0.05) < 4.5


def tolerance_table(successes: list[list[int]]) -> pd.DataFrame:
    rhos, rows = [0.0, 0.25, 0.5, 1.0, 2.0], []
    for d, counts in enumerate(successes):
        for rho, k in zip(rhos, counts, strict=True):
            p = k / 32
            rows.append({"design_id": 10 + d, "label": f"best_{d + 1}", "rho": rho, "runs": 32, "successes": k,
                         "p_success": p, "p_low": max(p - 0.1, 0.0), "p_high": min(p + 0.1, 1.0)})
    return pd.DataFrame(rows)


def test_tolerance_curves_stay_apart_even_when_all_zero():
    """Four designs with no success at any rho (a small grid): each design's markers and interval bars have
    their own x at every rho, there is no filled band to merge them, and the legend says they never succeed."""
    fig = robust_plots.tolerance_figure(tolerance_table([[0] * 5] * 4), 0.8)
    (ax,) = fig.axes
    xs = np.array([line.get_xdata() for line in ax.lines if line.get_marker() == "o"])
    assert xs.shape == (4, 5)
    for column in xs.T:
        assert len(np.unique(column)) == 4 and np.ptp(column) < 0.25  # apart, and still at their rho
    assert not [c for c in ax.collections if type(c).__name__ in ("PolyCollection", "FillBetweenPolyCollection")]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum("no success at any rho" in t for t in texts) == 4
    mixed = robust_plots.tolerance_figure(tolerance_table([[3, 5, 4, 2, 1], [0] * 5]), 0.8)
    texts = [t.get_text() for t in mixed.axes[0].get_legend().get_texts()]
    assert [("no success" in t) for t in texts if t.startswith("best")] == [False, True]


def test_locus_distance_medians_stand_out_from_their_boxes(monkeypatch, tmp_path):
    """Each box's median line is a colour of its own against the box (the default orange vanished in the orange
    box of the failures as high)."""
    from matplotlib.colors import to_rgb

    from pipeline.studies.sweep import figures

    drawn = []
    monkeypatch.setattr(figures, "save", lambda fig, path: drawn.append(fig) or path)
    analysed = pd.DataFrame({"group": ["success", "as_high", "failure"] * 4, "locus_distance": np.arange(12.0)})
    figures.locus_distance_figure(tmp_path / "d.png", analysed, 200.0)
    (ax,) = drawn[0].axes
    assert len(ax.patches) == 3
    for box in ax.patches:
        xs = box.get_path().vertices[:, 0]  # patch_artist boxes are paths in data coordinates
        # the median spans its box, no whisker or cap does
        (median,) = [ln for ln in ax.lines if np.allclose(sorted(ln.get_xdata()), [xs.min(), xs.max()])]
        face, line = (tuple(255 * v for v in to_rgb(c)) for c in (box.get_facecolor(), median.get_color()))
        assert delta_e(face, line) > DISTINCT
