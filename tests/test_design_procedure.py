"""Section 4 run forwards (`pipeline.model.statics`, `python -m pipeline.design`): the designs it proposes
are exactly those whose toe force is vertical for their K, the crouches it offers put the centre of mass
over the toe, and the procedure runs end to end."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.model import statics
from pipeline.model.design import PARAMETERS
from pipeline.model.robot import MM
from pipeline.studies.sweep.analytic import analyse, locus_test
from tests.conftest import jump_spec


@pytest.mark.parametrize(("tendon", "k"), [("wire", 0.1), ("eq1", 0.16), ("eq1_flipped", 0.05)])
def test_the_locus_is_where_the_toe_force_is_vertical_with_that_k(tendon, k):
    spec = jump_spec(f"tendon={tendon}")
    points = statics.locus(spec.robot, spec.tendon, k, spec.p0a, spec.p3a)
    assert len(points) > 100
    picked = points[:: len(points) // 20] / MM
    designs = pd.DataFrame(picked, columns=list(PARAMETERS)).assign(design_id=range(len(picked)))
    table = analyse(spec, designs)
    assert np.allclose(table["K"], k, atol=1e-9) and np.allclose(table["Fx"], 0.0, atol=1e-9)
    assert (table["eq4_rel_residual"] < 1e-9).all()  # Eq. (4)'s structure exactly


def test_the_offered_crouches_put_the_centre_of_mass_over_the_toe():
    robot = jump_spec().robot
    assert statics.com_ahead_of_toe(robot) / MM == pytest.approx(-29.807, abs=1e-3)  # the paper's crouch misses
    found = statics.crouches_over_the_toe(robot)
    assert len(found) >= 3
    for crouch in found:
        moved = statics.at_crouch(robot, crouch)
        assert abs(statics.com_ahead_of_toe(moved)) < 1e-9 and moved.crouch_problem() is None
        assert all(lo - 1e-12 <= a <= hi + 1e-12 for a, lo, hi in zip(crouch, robot.stop_lower, robot.stop_upper,
                                                                         strict=True))
    assert found[0][0] == robot.crouch[0] and found[0][2] == robot.crouch[2]  # the nearest moves the knee alone


def test_the_locus_test_says_which_group_is_closer():
    near = pd.DataFrame({"group": ["success"] * 20 + ["as_high"] * 20,
                         "locus_distance": np.r_[np.linspace(1, 5, 20), np.linspace(4, 30, 20)]})
    result = locus_test(near)
    assert result["p_value"] < 1e-4 and result["auc"] > 0.9 and result["median_successes_mm"] == 3.0
    far = near.assign(group=near["group"][::-1].to_numpy())
    assert locus_test(far)["p_value"] > 0.99


def test_the_procedure_runs_end_to_end(tmp_path):
    from pipeline.cli import check
    from pipeline.design import grid_study
    from pipeline.sim.checks import check_sweep_inputs
    from pipeline.studies import design

    run = tmp_path / "run"
    cfg = check("procedure", ["grid=smoke", "robust=quick", "tendon=eq1", "procedure.candidates=2",
                              "procedure.auto_ks=2", f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={run}"],
                check_sweep_inputs)  # what `python -m pipeline.design` checks, then runs
    design.write(run, design.run(cfg, grid_study))
    text = (run / "procedure.md").read_text()
    assert "**Verdict:**" in text and "the robot's crouch" in text and "the nearest crouch over the toe" in text
    candidates = pd.read_csv(run / "candidates.csv")
    assert 4 <= len(candidates) <= 8  # up to 2 per K and crouch (fewer where a K's designs barely enter the region)
    assert set(candidates["crouch"]) == {"the robot's crouch", "the nearest crouch over the toe"}
    assert {"category", "p_success", "p_low"} <= set(candidates.columns) and (run / "procedure_loci.png").exists()
    assert "![procedure_loci](procedure_loci.png)" in text and "Files: `procedure_loci.png`, `candidates.csv`." in text
