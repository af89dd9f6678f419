"""Your own robot (docs/robot.md): geometry given on the links follows a change of length, each geometric
check is one line before any work, the examples run end to end, and every run says which robot it is."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
from omegaconf import OmegaConf

from pipeline.cli import UsageError, check, compose_config
from pipeline.model.design import make_grid
from pipeline.model.robot import MM, build_robot
from pipeline.sim.jumper import settings_line
from tests.conftest import jump_config, jump_spec, study


def grid_of(*overrides: str):
    return OmegaConf.to_object(compose_config("pipeline", ["grid=smoke", *overrides])).grid


def test_the_grid_and_the_wire_end_follow_the_links():
    paper = grid_of()
    assert (paper.x_h, paper.y_h, paper.x_k, paper.y_k) == ([0.0, 30.0], [-125.0, -95.0], [-15.0, 15.0],
                                                            [-238.75, -208.75])  # Section 3.1's box, exactly
    short = grid_of("robot.thigh.height=100")
    assert short.y_h == paper.y_h and short.y_k == [-225.0, -195.0]  # the shank's region moves with the knee
    robot = build_robot(jump_config("robot.shank.height=90").robot)
    assert robot.p3a == pytest.approx((-15 * MM, -(125 + 113.75 + 90) * MM))  # P3a stays on the foot


CHECKS = [  # (overrides, the key named, the rule's words)
    (["robot.p0a=[-60,-78]"], "robot.p0a=[-60,-78]", "off the trunk and the actuator"),
    (["robot.p3a=[-60,0]"], "robot.p3a=[-60,0]", "off the foot"),
    (["robot.thigh_pulley.x=[0,80]"], "robot.thigh_pulley=", "off the thigh"),
    (["robot.shank_pulley.y=[-10,20]"], "robot.shank_pulley.y=[-10,20]", "crosses the knee"),
    (["grid.y_k=[-245,-215]"], "grid.y_k=[-245,-215]", "crosses the knee at -238.75 mm"),
    (["robot.p3a=[0,-60]"], "robot.p3a=[0.0, -60.0]", "the wire cannot extend the leg"),
    (["robot.foot_side=1"], "robot.foot_side", "lies"),  # the crouch puts the shank in the ground
    (["grid.y_k=[-200,-170]"], "grid.y_k=[-200,-170]", "reaches 68.75 mm above the knee, 68.75 mm off the shank"),
    (["grid.x_h=[0,60]"], "grid.x_h=[0,60]", "reaches 60 mm across the thigh from the hip, 45 mm off the thigh"),
    (["design.y_k=-100"], "design.y_k=-100", "puts P2a 138.75 mm above the knee, 138.75 mm off the shank"),
    (["design.x_h=-50"], "design.x_h=-50", "puts P1a -50 mm across the thigh from the hip, 35 mm off the thigh"),
]


@pytest.mark.parametrize("entry", ["jump", "pipeline", "optimize", "procedure", "calibrate", "sensitivity"])
def test_a_design_off_its_link_is_refused_by_every_entry_point(entry, tmp_path):
    with pytest.raises(UsageError) as err:
        check(entry, ["design.y_k=-100", f"hydra.run.dir={tmp_path / 'r'}"], writes_run_dir=False)
    assert str(err.value) == ("design.y_k=-100: puts P2a 138.75 mm above the knee, 138.75 mm off the shank, beyond "
                              "robot.lever=30 mm (design=middle is the middle of the robot's pulley regions)")


def test_the_shipped_designs_are_the_same_place_on_any_robot_s_links():
    """Table 2's means and the grid's best are Table 1's own numbers on Table 1's robot, and keep their
    offsets from the hip and the knee on a robot whose links differ."""
    from pipeline.model import paper

    for k in range(1, 5):
        d = jump_config(f"design=cluster{k}").design
        assert (d.x_h, d.y_h, d.x_k, d.y_k) == paper.CLUSTER_MEANS[k]  # bit for bit
        other = jump_config(f"design=cluster{k}", "robot=long_thigh").design
        robot = build_robot(jump_config("robot=long_thigh").robot)
        assert (other.x_h, other.y_h, other.x_k, other.y_k) == pytest.approx(robot.paper_means()[k], abs=1e-9)
        assert other.y_h == d.y_h and other.y_k == pytest.approx(d.y_k - 136.5 + 113.75)  # the knee is 22.75 lower
    best = jump_config("design=best_robust").design
    assert (best.x_h, best.y_h, best.x_k, best.y_k) == (24.0, -95.0, 1.5, -213.25)


@pytest.mark.parametrize(("overrides", "named", "rule"), CHECKS, ids=[c[0][0] for c in CHECKS])
def test_each_geometric_check_is_one_line_before_any_work(overrides, named, rule, tmp_path):
    from pipeline.sim.checks import check_sweep_inputs

    with pytest.raises(UsageError) as err:
        check("pipeline", [*overrides, f"cache_dir={tmp_path / 'c'}", f"hydra.run.dir={tmp_path / 'r'}"],
              check_sweep_inputs)
    message = str(err.value)
    assert named in message and rule in message and "\n" not in message, message


def test_a_bad_geometry_from_the_command_line_prints_one_line(tmp_path):
    result = subprocess.run([sys.executable, "-m", "pipeline", "robot.shank_pulley.y=[-10,20]",
                             f"cache_dir={tmp_path / 'c'}", f"hydra.run.dir={tmp_path / 'r'}"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and result.stderr.count("\n") == 1 and "crosses the knee" in result.stderr
    assert not (tmp_path / "r").exists()


def test_every_run_says_which_robot():
    assert "robot paper (Table 1)" in settings_line(jump_spec())
    line = settings_line(jump_spec("robot.thigh.height=100", "robot.kp_flight=0.4"))
    assert "robot.thigh 30, 20, 100, 25 (paper 30, 20, 113.75, 25)" in line and "robot.kp_flight 0.4" in line


# each grid: its own pulley regions' corners and centres or corners only (scaled: 45 mm wide, the others 30 mm);
# the robust stages run for the scaled robot, whose links and actuator all differ (the others' differ in one link)
@pytest.mark.parametrize("example", [["robot=scaled", "actuator=strong", "grid.step=22.5", "robust=quick"],
                                     ["robot=long_foot", "grid.step=30", "robust=off"],
                                     ["robot=long_thigh", "grid.step=30", "robust=off"]],
                         ids=["scaled", "long_foot", "long_thigh"])
def test_the_example_robots_run_end_to_end(example, tmp_path):
    from pipeline.sim.checks import check_sweep_inputs

    run = tmp_path / "run"
    overrides = ["grid=smoke", *example, "sim=mujoco", f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={run}"]
    cfg = check("pipeline", overrides, check_sweep_inputs)  # the command line's checks, then its study
    study(cfg, run, log=lambda _: None)
    outcomes = pd.read_parquet(run / "outcomes.parquet")
    name = example[0].split("=")[1]
    designs = len(make_grid(cfg.grid))  # its own pulley regions
    assert len(outcomes) == designs and outcomes["category"].notna().all()
    report = (run / "report.md").read_text()
    assert f"robot {name} (" in report and ("## Robust designs" in report) == ("robust=quick" in example)
    assert f"The paper's numbers are Table 1's robot's; robot {name} differs from it" in report
    assert outcomes["y_h"].min() == cfg.grid.y_h[0] and outcomes["y_k"].max() == cfg.grid.y_k[1]
    assert json.loads((run / "summary.json").read_text())["designs"] == designs
