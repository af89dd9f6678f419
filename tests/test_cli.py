"""Bad input on the command line: exit status 2 and one line naming the key, the value and the rule."""

from __future__ import annotations

import subprocess
import sys

import pytest

BAD = [
    ("sim.dt=-0.001", "sim.dt"),
    ("sim.dt=0", "sim.dt"),
    ("sim.dt=abc", "sim.dt"),
    ("sim.max_time=0", "sim.max_time"),
    ("sim.friction=-1", "sim.friction"),
    ("sim.restitution=1.5", "sim.restitution"),
    ("actuator.tension=-5", "actuator.tension"),
    ("robot.thigh.height=-113.75", "robot.thigh.height"),
    ("robot.foot.mass=0", "robot.foot.mass"),
    ("sim.foo=1", "sim.foo"),
    ("tendon=nonsense", "tendon/nonsense"),
    ("tendon.model=nonsense", "tendon.model"),
    ("sim=mujoco sim.mujoco.warmstart=true", "sim.mujoco.warmstart"),  # the native wire batches designs
]


def run_jump(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline.jump", *args], capture_output=True, text=True)


def jump_in_process(monkeypatch, capsys, *args: str) -> subprocess.CompletedProcess:
    """`pipeline.jump.main()` as the process runs it (same argv, same exit), without a new interpreter."""
    from pipeline import jump

    monkeypatch.setattr(sys, "argv", ["pipeline.jump", *args])
    with pytest.raises(SystemExit) as done:
        jump.main()
    out, err = capsys.readouterr()
    return subprocess.CompletedProcess(sys.argv, done.value.code, out, err)


def assert_bad_value_line(result: subprocess.CompletedProcess, named: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0], result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(("override", "named"), BAD)
def test_bad_value_exits_2_with_one_line(override, named, monkeypatch, capsys):
    assert_bad_value_line(jump_in_process(monkeypatch, capsys, *override.split()), named)


def test_bad_value_as_a_process_exits_2_with_one_line():
    """The real process (its exit status, nothing else on stderr) for one case; the rest run in-process."""
    override, named = BAD[0]
    assert_bad_value_line(run_jump(*override.split()), named)


def test_wire_through_a_joint_is_bad_input_for_a_single_jump():
    result = run_jump("design.x_h=0", "design.y_h=-125")
    assert result.returncode == 2
    assert "P1a lies on its joint axis" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_one_jump_prints_its_outcome_block():
    result = run_jump("design=cluster2", "sim.max_time=1.0")
    assert result.returncode == 0, result.stderr
    for label in ("lift-off", "max heel / toe", "jump height", "landing", "wire travel", "energy budget"):
        assert label in result.stdout


def test_a_low_jump_that_falls_reads_as_one_story():
    """The category (decided by the height) and the rule that ended the run (a fall) are said apart."""
    result = run_jump("sim=mujoco", "design.x_h=0", "design.y_h=-110", "design.x_k=15", "design.y_k=-238.75")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "outcome         too_low: lifted off, but the jump is not above the threshold" in lines
    assert any(line.startswith("run ended       at ") and line.endswith(
        "steps: a link other than the foot touched the ground (fell)") for line in lines), lines
    assert "> 0 is numerical error" in result.stdout  # tendon=wire: energy-consistent


def test_the_energy_line_knows_eq1_is_not_energy_consistent():
    from pipeline.sim.describe import describe
    from pipeline.sim.outcome import TOO_LOW, Outcome

    outcome = Outcome(TOO_LOW, "touchdown_below_threshold", True, 0.12, 29.0, 7.0, 7.0, 136.0, True, 0.195, False,
                      False, 0.195, 195, -4.2, -0.042, 0.042, 0.0325, 0.0032, 0.0776)
    eq1, wire = describe(outcome, 200.0, False), describe(outcome, 200.0, True)
    assert "not energy-consistent: an excess is the model's, not numerical error" in eq1
    assert "numerical error)" not in eq1.replace("not numerical error", "") and "> 0 is numerical error" in wire
