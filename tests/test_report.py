"""report.md read back: it opens with what the run found, in the run's own numbers, before its settings; a
tolerance table of zeros is one line."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.config import RobustConfig
from pipeline.model import paper
from pipeline.studies.sweep.robust.report import _tolerance_text
from pipeline.studies.sweep.robust.results import RobustResults
from tests.conftest import study
from tests.test_plots import tolerance_table

# the smoke grid in MuJoCo with a small robust stage: no success, so every tolerance curve is zero
SMALL = ["grid=smoke", "sim=mujoco", "robust.max_runs=16", "robust.refine=2", "robust.refine_runs=32",
         "robust.tolerance_runs=8", "robust.recordings=0", "replay.enabled=false", "stability.factors=[]"]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    cfg = OmegaConf.to_object(compose_config("pipeline", [*SMALL, f"cache_dir={tmp / 'cache'}"]))
    study(cfg, tmp / "run", log=lambda _: None)
    return tmp / "run"


def test_report_opens_with_its_verdict_then_settings(run):
    """The lines after the title say how many designs succeed against the paper's 658, whether the paper's
    cluster means succeed in each engine, and whether any design is robust with the best p and its interval,
    each taken from the run's tables; then come the settings."""
    lines = (run / "report.md").read_text().splitlines()
    outcomes = pd.read_parquet(run / "outcomes.parquet")
    engines = pd.read_csv(run / "paper_means_in_engines.csv")
    robust = pd.read_parquet(run / "robust.parquet")
    assert lines[0] == "# jumpwire report" and lines[1] == ""
    found = int((outcomes["category"] == "success").sum())
    assert lines[2].startswith(f"- **{found:,} of {len(outcomes):,} designs succeed**")
    assert f"the paper reports {paper.SOLUTIONS} " in lines[2]
    for engine, rows in engines.groupby("engine"):
        ok = int((rows["category"] == "success").sum())
        assert f"{engine} {ok} of {len(rows)} (" in lines[3], engine
    assert lines[3].startswith("- **None of the paper's four Table 2 cluster means succeeds**") == (
        not (engines["category"] == "success").any())
    best = robust.sort_values(["p_low", "p_success", "design_id"], ascending=[False, False, True]).iloc[0]
    robust_designs = int((robust["p_low"] > json.loads((run / "summary.json").read_text())["robust"]["p_min"]).sum())
    assert lines[4].startswith("- **No design is robust**" if robust_designs == 0 else f"- **{robust_designs} design")
    if best["successes"] == 0:  # no design to call the most reliable (the smoke grid's case)
        assert "most reliable" not in lines[4]
        assert f"No design succeeded in any of its runs ({len(robust):,} designs, {robust['runs'].sum():,} runs)" \
            in lines[4]
    else:
        assert (f"design {int(best['design_id'])} " in lines[4] and f"p_success {best['p_success']:.2f}, "
                f"{int(best['successes'])}/{int(best['runs'])} runs, 95 % interval [{best['p_low']:.2f}, "
                f"{best['p_high']:.2f}]" in lines[4])
    assert lines[5] == "" and lines[6].startswith("Settings: robot paper (Table 1), engine mujoco, dt 1 ms")


def test_a_tolerance_table_of_zeros_is_one_line(run):
    """The smoke grid's tolerance runs never succeed: report.md says so in one line, with no table row per rho."""
    text = (run / "report.md").read_text()
    tolerance = pd.read_parquet(run / "robust_tolerance.parquet")
    assert len(tolerance) > 4 and tolerance["successes"].sum() == 0  # the case this test is about
    section = text[text.index("### Tolerance radius"):text.index("![robust_tolerance](robust_tolerance.png)")]
    assert "| rho |" not in section and "| radius_certified |" not in section
    (line,) = [ln for ln in section.splitlines() if "no success in any run at any rho" in ln]
    for design_id in tolerance["design_id"].unique():
        assert f"{design_id} (" in line
    assert f"{tolerance['runs'].max()} runs each" in line and "no tolerance radius" in section


def robust_results(tolerance: pd.DataFrame, radii: pd.DataFrame) -> RobustResults:
    empty = pd.DataFrame()
    return RobustResults(rc=RobustConfig(), entered=0, table=empty, labels=empty, table2=empty, paper=empty,
                         tolerance=tolerance, radii=radii, distances=empty, recordings=empty, recording_files={},
                         dt_levels=empty)


def test_only_the_designs_without_a_success_are_folded():
    """A design that succeeds at some rho keeps its rows and its radius; the zero designs are one line."""
    tolerance = tolerance_table([[30, 28, 20, 9, 2], [0] * 5, [0] * 5])
    radii = pd.DataFrame({"design_id": [10, 11, 12], "label": ["best_1", "best_2", "best_3"],
                          "radius_certified": [0.25, np.nan, np.nan], "radius_estimated": [0.5, np.nan, np.nan]})
    text = "\n".join(_tolerance_text(robust_results(tolerance, radii), 0.8))
    cells = [ln.strip("| ").split(" | ") for ln in text.splitlines() if ln.startswith("| 1")]
    assert [c[0] for c in cells if len(c) == 4] == ["10", "11", "12"]  # the radii, every design
    assert [(c[0], c[2]) for c in cells if len(c) == 8] == [("10", f"{rho:.2f}") for rho in (0, 0.25, 0.5, 1, 2)]
    assert "Designs 11 (best_2), 12 (best_3): no success in any run at any rho" in text
    assert "Each row is 32 runs, [p_low, p_high] its 95% Wilson interval" in text  # small samples say so
