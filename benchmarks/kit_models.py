"""The build kit's model files against the project's own models: for each robot given (default: the shipped
winner and Table 1's robot at the four cluster means), the kit's URDF loaded in pybullet (the wire's torques
from our stepping loop) and its MJCF loaded in MuJoCo (the native tendon and motor) jump beside the
project's pybullet and MuJoCo models. Prints category and height of each, and whether the outcome rows are
identical in every field.

    PYTHONPATH=. .venv/bin/python benchmarks/kit_models.py ["override override ..." ...]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from omegaconf import OmegaConf

from pipeline.build import specs_of
from pipeline.cli import compose_config
from pipeline.kit import write_kit
from pipeline.sim import jumper
from pipeline.sim.engine.mujoco_engine import MuJoCoWireEngine
from pipeline.sim.engine.pybullet_engine import PyBulletEngine
from pipeline.sim.jumper import Jumper, simulate

ROBOTS = ["+optimized=best", "design=cluster1", "design=cluster2", "design=cluster3", "design=cluster4"]


def compare(overrides: str, where: Path) -> list[tuple[str, object, object]]:
    cfg = OmegaConf.to_object(compose_config("build", overrides.split()))
    specs = specs_of(cfg)
    write_kit(where, cfg, specs, None)
    engine = PyBulletEngine(specs.pybullet.physics, urdf=(where / "jumpwire.urdf").read_text())
    try:
        urdf = Jumper(specs.pybullet, engine=engine).run_specs([specs.pybullet])[0][0]
    finally:
        engine.close()
    text = (where / "jumpwire.xml").read_text()
    native = jumper.native_engine
    jumper.native_engine = lambda physics, capacity: MuJoCoWireEngine(physics, capacity, text)
    try:
        mjcf = simulate(specs.mujoco)[0]
    finally:
        jumper.native_engine = native
    return [("pybullet / URDF", simulate(specs.pybullet)[0], urdf), ("MuJoCo / MJCF", simulate(specs.mujoco)[0], mjcf)]


def main(robots: list[str]) -> None:
    print("| robot | engine / file | project's model | the kit's file | rows identical |")
    print("|---|---|---|---|---|")
    for overrides in robots:
        with tempfile.TemporaryDirectory() as where:
            for name, ours, theirs in compare(overrides, Path(where)):
                differ = sorted(ours.differences(theirs.as_row()))
                same = f"no: {', '.join(differ)}" if differ else "yes"
                print(f"| {overrides} | {name} | {ours.category}, {ours.height:.2f} mm | {theirs.category}, "
                      f"{theirs.height:.2f} mm | {same} |")


if __name__ == "__main__":
    main(sys.argv[1:] or ROBOTS)
