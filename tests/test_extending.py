"""The extension points of docs/extending.md, each as the walk-through says: every registered engine is
complete; a new engine is one module, one registry row and one YAML; a new robust factor leaves the
existing members unchanged and reaches the report and the recordings."""

from __future__ import annotations

import dataclasses
import importlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.config import CONF_DIR, ENGINES, RobustConfig, validate
from pipeline.ensembles import factors as robust_factors
from pipeline.execution.cache import code_version
from pipeline.sim.libraries import library_problem
from tests.conftest import jump_config, jump_spec

ROOT = Path(__file__).resolve().parents[1]
TORQUE_METHODS = ("reset", "read", "set_friction", "step", "contacts", "advance", "close")
NATIVE_METHODS = ("load", "start", "state", "rollout", "checkpoint", "restore", "close")


@pytest.mark.parametrize("name", list(ENGINES))
def test_every_registered_engine_is_complete(name):
    entry = ENGINES[name]
    assert entry.name == name and entry.install and entry.version()
    problem = library_problem(name)
    if problem is not None:  # a missing library is one line saying how to install it
        assert entry.install in problem
        pytest.skip(problem)
    module = importlib.import_module(entry.module)
    torque = getattr(module, entry.torque_engine)
    assert all(callable(getattr(torque, m, None)) for m in TORQUE_METHODS)
    if entry.native_engine is not None:
        native = getattr(module, entry.native_engine)
        assert all(callable(getattr(native, m, None)) for m in NATIVE_METHODS)
    text = yaml.safe_load((Path(CONF_DIR) / "sim" / f"{name}.yaml").read_text())
    assert text["engine"] == name
    assert (name in text) == (entry.settings is not None)  # its settings block, if it has one
    if entry.settings is not None:
        assert set(text[name]) <= {f.name for f in dataclasses.fields(entry.settings)}
    cfg = jump_config(f"sim={name}")
    validate(cfg)
    spec = jump_spec(f"sim={name}")
    assert str(spec.physics.engine) == name and spec.native == (entry.native_wire and str(cfg.tendon.model) == "wire")
    versions = {code_version("pipeline.runs.simulate", other) for other in ENGINES}
    assert len(versions) == len(ENGINES)  # each engine's code and library are in its own cache keys


TOY_MODULE = '''"""A toy engine for the walk-through test: pybullet under another name."""

from pipeline.sim.engine.pybullet_engine import PyBulletEngine


class ToyEngine(PyBulletEngine):
    """pybullet, registered as `toy`."""
'''
TOY_ROW = ('    Engine("toy", "pipeline.sim.engine.toy_engine", "ToyEngine", None, "pybullet",\n'
           '           "pip install pybullet", package_version("pybullet")),\n')
PROBE = """
import json, sys
from omegaconf import OmegaConf
from pipeline.cli import compose_config
from pipeline.config import EngineName
from pipeline.execution.cache import code_version
from pipeline.model.design import make_grid
from pipeline.sim.spec import run_spec
from pipeline.runs.simulate import simulate_chunk
rows = {}
for engine in ("pybullet", "toy"):
    cfg = OmegaConf.to_object(compose_config("pipeline", ["grid=smoke", "grid.step=30", f"sim={engine}"]))
    table = simulate_chunk(run_spec(cfg).sweep_key(), make_grid(cfg.grid))
    rows[engine] = table.drop(columns="design_id").to_json()
print(json.dumps({"names": [str(e) for e in EngineName], "same": rows["pybullet"] == rows["toy"],
                  "keys": len({code_version("pipeline.runs.simulate", e) for e in ("pybullet", "toy")})}))
"""


def test_an_engine_is_one_module_one_registry_row_and_one_yaml(tmp_path):
    """docs/extending.md, "Add an engine", done on a copy of the package: the new engine runs a jump and a
    sweep, gives pybullet's numbers (it is pybullet), and has cache keys of its own."""
    for part in ("pipeline", "conf"):
        shutil.copytree(ROOT / part, tmp_path / part, ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "pipeline" / "sim" / "engine" / "toy_engine.py").write_text(TOY_MODULE)
    registry = tmp_path / "pipeline" / "config" / "engines.py"
    text = registry.read_text()
    anchor = "ENGINES: dict[str, Engine] = {e.name: e for e in (\n"
    assert anchor in text
    registry.write_text(text.replace(anchor, anchor + TOY_ROW))
    conf = (Path(CONF_DIR) / "sim" / "pybullet.yaml").read_text().replace("engine: pybullet", "engine: toy")
    (tmp_path / "conf" / "sim" / "toy.yaml").write_text(conf)
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    jump = {e: subprocess.run([sys.executable, "-m", "pipeline.jump", f"sim={e}"], capture_output=True, text=True,
                              cwd=tmp_path, env=env, timeout=120) for e in ("pybullet", "toy")}
    assert jump["toy"].returncode == 0, jump["toy"].stderr
    assert jump["toy"].stdout.replace("engine toy", "engine pybullet") == jump["pybullet"].stdout
    probe = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=tmp_path, env=env,
                           timeout=300)
    assert probe.returncode == 0, probe.stderr
    result = json.loads(probe.stdout.strip().splitlines()[-1])
    assert "toy" in result["names"] and result["same"] and result["keys"] == 2


def _tension_drift(spec, u, rc):
    return spec.with_tension(spec.tension * (1.0 + 0.01 * (2.0 * u[0] - 1.0)))


DRIFT = robust_factors.Factor("tension_drift", lambda rc: 1, _tension_drift, lambda rc: "tension drift +-1 %",
                              lambda member, nominal: {"drift_N": round(member.tension - nominal.tension, 3)})


def test_a_new_factor_leaves_the_existing_members_unchanged():
    """docs/extending.md, "Add a robust factor": a row of its own (its own Sobol block, seeded by its name)
    changes no column of the others, and a member is the old member with the new factor applied."""
    rc = RobustConfig()
    extended = (*robust_factors.FACTORS, DRIFT)
    old, new = robust_factors.draws(rc, 64), robust_factors.draws(rc, 64, extended)
    for name, columns in old.items():
        np.testing.assert_array_equal(new[name], columns)
    assert new["tension_drift"].shape == (64, 1) and not np.isin(new["tension_drift"], new["tension"]).any()
    nominal = jump_spec("sim=mujoco")
    for j in range(8):
        before = robust_factors.member(nominal, old, j, rc)
        after = robust_factors.member(nominal, new, j, rc, extended)
        assert after == _tension_drift(before, new["tension_drift"][j], rc)
    assert "tension drift +-1 %" in robust_factors.describe(rc, extended)
    shown = robust_factors.shown(after, nominal, extended)
    assert "drift_N" in shown and {"dx_h", "tension_N", "friction", "dp0a", "dt_ms"} <= set(shown)
