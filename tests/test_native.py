"""Designs run side by side in an engine that runs the wire itself (pipeline/sim/native.py, MuJoCo), and the
block-wise outcome rules (pipeline/rules.py): results must not depend on batching or block length, and
the native wire must be the Python wire."""

from __future__ import annotations

import json

import pytest

from pipeline.sim import native as native_loop
from pipeline.sim import python_loop
from pipeline.sim.jumper import Jumper
from pipeline.sim.spec import run_spec
from tests.conftest import jump_config, jump_spec
from tests.test_jump import CLUSTERS, grid_sample

pytest.importorskip("mujoco")

from pipeline.sim.engine.mujoco_engine import MuJoCoEngine, MuJoCoWireEngine  # noqa: E402

DESIGNS = [*CLUSTERS.values(), *grid_sample(36, seed=11)]


def _rows(jumper: Jumper, designs, one_at_a_time: bool = False) -> list[str]:
    if one_at_a_time:
        return [json.dumps(jumper.run(d)[0].as_row()) for d in designs]
    return [json.dumps(o.as_row()) for o, _ in jumper.run_many(designs)]


@pytest.fixture(scope="module")
def native() -> Jumper:
    jumper = Jumper(jump_spec("sim=mujoco"))
    assert isinstance(jumper.engine, MuJoCoWireEngine)
    yield jumper
    jumper.close()


@pytest.fixture(scope="module")
def batched(native) -> list[str]:
    return _rows(native, DESIGNS)


def test_batched_equals_one_at_a_time(native, batched):
    assert _rows(native, DESIGNS, one_at_a_time=True) == batched
    shuffled = DESIGNS[::-1]
    assert _rows(native, shuffled)[::-1] == batched


def test_native_result_independent_of_block_length(native, batched, monkeypatch):
    """Short blocks put lift-off, touch-down and the stop in different blocks and force re-runs of the
    block that holds lift-off: the rows must not change at all."""
    monkeypatch.setattr(native_loop, "BLOCK", 5)
    assert _rows(native, DESIGNS) == batched


def test_python_loop_result_independent_of_block_length(monkeypatch):
    cfg = jump_config()
    designs = DESIGNS[:12]
    long_blocks = _rows(Jumper(run_spec(cfg)), designs)
    monkeypatch.setattr(python_loop, "BLOCK", 3)
    assert _rows(Jumper(run_spec(cfg)), designs) == long_blocks


def test_native_wire_is_the_python_wire(native, batched):
    """MuJoCo's tendon motor and position actuators against the same MuJoCo model driven by the Python
    wire torques and PD: the same outcomes, to rounding."""
    cfg = jump_config("sim=mujoco")
    python = Jumper(run_spec(cfg), engine=MuJoCoEngine(run_spec(cfg).physics))
    categories = set()
    for row, design in zip(batched, DESIGNS, strict=True):
        a, b = json.loads(row), python.run(design)[0].as_row()
        categories.add(a["category"])
        assert (a["category"], a["stop_reason"], a["steps"]) == (b["category"], b["stop_reason"], b["steps"])
        for key in ("height", "max_com", "wire_travel"):
            assert a[key] == pytest.approx(b[key], abs=1e-6)  # [mm]
        for key in ("tendon_work", "energy_gain"):
            assert a[key] == pytest.approx(b[key], rel=1e-6, abs=1e-9)  # [J]
    assert {"too_low", "fell"} <= categories  # the sample covers more than one way to end


FLIGHT = ("robot.kp_flight=0.4", "robot.kd_flight=0.02")  # a landing controller stiffer than the push-off PD


@pytest.mark.parametrize("short_blocks", [False, True])
def test_flight_gains_natively_are_the_python_flight_gains(monkeypatch, short_blocks):
    """The landing PD after lift-off: MuJoCo switching its actuators' gains per slot (short blocks put lift-off
    inside a block) gives the outcomes of the Python loop applying them, and they change the landing."""
    if short_blocks:
        monkeypatch.setattr(native_loop, "BLOCK", 5)
    spec = jump_spec("sim=mujoco", *FLIGHT)
    native, python = Jumper(spec), Jumper(spec, engine=MuJoCoEngine(spec.physics))
    plain = Jumper(jump_spec("sim=mujoco"))
    changed = 0
    for design in DESIGNS[:16]:
        a, b = native.run(design)[0].as_row(), python.run(design)[0].as_row()
        assert (a["category"], a["stop_reason"], a["steps"]) == (b["category"], b["stop_reason"], b["steps"])
        assert a["height"] == pytest.approx(b["height"], abs=1e-6) and a["t_liftoff"] == b["t_liftoff"]
        before = plain.run(design)[0].as_row()
        assert a["t_liftoff"] == before["t_liftoff"]  # the push-off is the paper's PD either way
        changed += a["steps"] != before["steps"] or a["category"] != before["category"]
    assert changed  # the landing PD acts


def test_flight_gains_equal_to_the_push_off_gains_change_nothing(batched):
    same = Jumper(jump_spec("sim=mujoco", "robot.kp_flight=0.01", "robot.kd_flight=0.001"))
    assert _rows(same, DESIGNS) == batched
