"""The side-by-side recording of a design's ensemble members: what the file holds, not a snapshot."""

from __future__ import annotations

import colorsys
import itertools
from collections import defaultdict
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from rerun.chunk import RrdReader

from pipeline.config import RobustConfig
from pipeline.ensembles.members import pick_members, record_members
from pipeline.model.design import PARAMETERS
from pipeline.model.robot import LINKS
from pipeline.outputs.palette import CATEGORY_COLOR_NAMES, CATEGORY_COLORS, shades
from pipeline.sim.outcome import SUCCESS
from tests.conftest import jump_spec
from tests.test_plots import delta_e
from tests.test_replay import blueprint_components

# the coarse grid's most reliable design in MuJoCo (p 0.30 of 256 runs): some members land, others fall
BEST = {"design_id": 10634, "x_h": 21.0, "y_h": -95.0, "x_k": 12.0, "y_k": -214.75, "label": "best_1"}


def rgba(color: tuple[int, int, int]) -> int:
    return int.from_bytes(bytes([*color, 255]), "big")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    rc = replace(RobustConfig(), recordings=4)
    table, files = record_members(jump_spec("sim=mujoco"), rc, pd.DataFrame([BEST]))
    ((name, data),) = files.items()
    path = tmp_path_factory.mktemp("members") / "members.rrd"
    path.write_bytes(data)
    chunks = defaultdict(list)
    for chunk in RrdReader(path).stream().to_chunks():
        chunks[chunk.entity_path].append(chunk.to_record_batch())
    return table, name, chunks, path


def static(chunks, entity: str, component: str) -> list:
    (value,) = [b.column(component).to_pylist()[-1] for b in chunks[entity] if component in b.schema.names
                and "sim_time" not in b.schema.names]
    return value


def test_one_file_with_every_member_in_its_own_cell(recorded):
    table, name, chunks, _ = recorded
    assert name == "replay/robust_best_1_design_10634_members.rrd" and len(table) == 4
    assert (table["recording"] == name).all() and table["member"].is_monotonic_increasing
    members = {e.split("/")[2] for e in chunks if e.startswith("/world/member_")}
    assert members == {f"member_{i}" for i in range(4)}
    origins = [tuple(np.ravel(static(chunks, f"/world/member_{i}", "Transform3D:translation"))) for i in range(4)]
    assert len(set(origins)) == 4  # no two members drawn on top of each other
    for i in range(4):
        assert {f"/world/member_{i}/robot/{link}" for link in LINKS} <= set(chunks)
        assert f"/world/member_{i}/wire" in chunks and f"/plots/height/member_{i}" in chunks


def test_members_coloured_by_outcome_with_their_parameters(recorded):
    table, _, chunks, _ = recorded
    assert SUCCESS in set(table["outcome"]) and len(set(table["outcome"])) >= 2  # lands and fails side by side
    text = static(chunks, "/info/members", "TextDocument:text")[0]
    for i, row in enumerate(table.itertuples(index=False)):
        colours = {}
        for link in LINKS:
            (logged,) = static(chunks, f"/world/member_{i}/robot/{link}", "Boxes3D:colors")  # all the link's boxes
            colours[link] = tuple(logged.to_bytes(4, "big")[:3])
        # each link a shade of the outcome's colour (its hue), the links told apart (trunk darkest, foot lightest)
        assert colours == shades(CATEGORY_COLORS[row.outcome])
        hue = colorsys.rgb_to_hsv(*(c / 255 for c in CATEGORY_COLORS[row.outcome]))[0]
        for rgb in colours.values():
            assert abs(colorsys.rgb_to_hsv(*(c / 255 for c in rgb))[0] - hue) < 0.02
        assert min(delta_e(a, b) for a, b in itertools.combinations(colours.values(), 2)) >= 10
        assert [sum(colours[link]) for link in LINKS] == sorted(sum(c) for c in colours.values())
        # each cell says which member it holds
        assert static(chunks, f"/world/member_{i}/label", "Points3D:labels") == [f"member {row.member}: {row.outcome}"]
        assert static(chunks, f"/world/member_{i}/label", "Points3D:show_labels") == [True]
        hover = static(chunks, f"/world/member_{i}/robot/trunk", "Boxes3D:labels")[0]
        assert f"member {row.member}" in hover and f"friction {row.friction}" in hover
        assert f"| {row.member} | {row.outcome} |" in text
    # the members differ in their perturbations (and, with two dt levels, in the timestep)
    assert table["tension_N"].nunique() == 4 and set(table["dt_ms"]) == {1.0, 0.5}
    assert np.isfinite(table["height_mm"]).all() and set(PARAMETERS) <= set(BEST)


def test_pick_members_shows_every_outcome():
    cats = ["fell"] * 5 + [SUCCESS, "too_low", "fell", SUCCESS]
    assert pick_members(cats, 4) == [0, 5, 6, 8]  # a success, a fall, a too-low, then the next success
    assert pick_members(cats, 20) == list(range(len(cats)))



def test_height_plot_keeps_its_legend_off_the_curves(recorded):
    """The members' plot hides its legend (an entry per member over the curves) and its title says how the
    curves are coloured: by outcome, the colours the key panel names and the curves carry."""
    table, _, chunks, path = recorded
    components = blueprint_components(path)
    (view,) = [p for p, c in components.items() if c.get("ViewBlueprint:class_identifier") == ["TimeSeries"]]
    assert components[f"{view}/PlotLegend"]["PlotLegend:visible"] == [False]
    assert "each member in its outcome's colour" in components[view]["ViewBlueprint:display_name"][0]
    key = static(chunks, "/info/key", "TextDocument:text")[0]
    for i, row in enumerate(table.itertuples(index=False)):
        assert static(chunks, f"/plots/height/member_{i}", "SeriesLines:colors") == [rgba(CATEGORY_COLORS[row.outcome])]
        assert f"{CATEGORY_COLOR_NAMES[row.outcome]}** {row.outcome}" in key
