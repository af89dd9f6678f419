"""The cross-engine comparison: metrics that must hold by construction, and a real smoke run."""

from __future__ import annotations

import pandas as pd
from omegaconf import OmegaConf

from pipeline.cli import compose_config
from pipeline.sim.engine_specs import engine_sim, engine_specs
from pipeline.studies import compare
from pipeline.studies.compare.study import pair_metrics


def test_identical_tables_agree_completely_and_shifted_heights_show():
    table = pd.DataFrame({"design_id": range(6), "category": ["success", "fell", "too_low"] * 2,
                          "height": [250.0, 230.0, 120.0, 260.0, 210.0, 90.0]})
    same = pair_metrics(table, table, 200.0)
    assert same["outcome_agrees"] == same["jaccard_success"] == same["jaccard_height_gt_threshold"] == 1.0
    assert same["height_median_diff_mm"] == 0.0
    lower = table.assign(height=table["height"] - 40.0, category="too_low")
    moved = pair_metrics(table, lower, 200.0)
    assert moved["height_median_diff_mm"] == -40.0 and moved["jaccard_success"] == 0.0
    assert moved["outcome_agrees"] == 2 / 6


def test_engine_settings_come_from_each_engines_yaml():
    mujoco = engine_sim("mujoco")
    assert str(mujoco.engine) == "mujoco" and mujoco.mujoco.integrator == "Euler" and mujoco.dt == 0.001
    assert str(engine_sim("pybullet").engine) == "pybullet"
    cfg = OmegaConf.to_object(compose_config("pipeline", ["sim.dt=0.0005"]))
    specs = engine_specs(cfg, ["ode", "mujoco"])
    assert list(specs) == ["ode", "mujoco"] and {s.dt for s in specs.values()} == {0.0005}
    assert specs["mujoco"].physics.settings == mujoco.mujoco and specs["ode"].physics.settings == engine_sim("ode").ode


def test_smoke_grid_in_two_engines(tmp_path):
    cfg = OmegaConf.to_object(compose_config("pipeline", [
        "grid=smoke", f"cache_dir={tmp_path / 'cache'}", "executor.n_jobs=1",
        "compare.engines=[pybullet,mujoco]", "compare.dts=[0.001]"]))
    result = compare.run(cfg, log=lambda _: None)
    compare.write(tmp_path / "run", result, log=lambda _: None)
    pairs = result.pairs
    assert len(pairs) == 1 and pairs["designs"].iloc[0] == 81 - 17  # degenerate designs left out
    assert 0.5 < pairs["outcome_agrees"].iloc[0] <= 1.0
    text = (tmp_path / "run" / "engines.md").read_text()
    assert "Which conclusions hold in every engine" in text and (tmp_path / "run" / "disagreement_dt1ms.png").exists()
    # the report names exactly the files the writer wrote, through the same declarations
    assert "![disagreement_dt1ms](disagreement_dt1ms.png)" in text and "Table: `engines.csv`." in text
    files = {f.name for f in (tmp_path / "run").iterdir()}
    assert {"engines.csv", "engines.parquet", "engines_paper_means.csv"} <= files
