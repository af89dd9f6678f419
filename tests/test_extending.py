"""The extension points of docs/extending.md, each as the walk-through says: every registered engine is
complete; a new engine is one module, one registry row and one YAML; a new robust factor leaves the
existing members unchanged and reaches the report and the recordings; a new outcome rule is one member and
one row of the rules' table, and ends the runs it fires in and no other."""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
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
from pipeline.sim.jumper import simulate
from pipeline.sim.libraries import library_problem
from pipeline.sim.outcome import CATEGORIES, FELL, Outcome
from pipeline.sim.rules import RULES, StopReason, rule_of
from tests.conftest import ONE_ENGINE_STUDY, jump_config, jump_spec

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


def test_every_stop_reason_is_one_row_of_the_rules_table():
    """docs/extending.md, "Add an outcome rule": a member of StopReason without its row (or a row twice) would
    end runs no rule describes; each row's category is one the outcome tables know."""
    assert sorted(rule.reason for rule in RULES) == sorted(StopReason)
    assert all(rule.category in CATEGORIES and rule.words for rule in RULES)
    assert all(rule_of(str(reason)) is rule_of(reason) is not None for reason in StopReason)
    assert rule_of("pulley P1a lies on its joint axis") is None  # a run not simulated keeps its own reason


TIPPED_MEMBER = '    TIPPED = "tipped"\n'
TIPPED_TEST = '''def _tipped(rules: Rules, log: StepLog, touchdown: int | None) -> int | None:
    """The first state from lift-off on with the trunk turned more than 90 degrees from the crouch."""
    if log.liftoff is None:
        return None
    first = _first(np.abs(log.q[log.liftoff:log.n + 1, 2] - log.q[0, 2]) > math.pi / 2)
    return None if first is None else log.liftoff + first


'''
TIPPED_ROW = ('    Rule(StopReason.TIPPED, FELL, "the trunk turned past 90 degrees in flight",\n'
              '         lambda rules, b: b.liftoff >= 0, _tipped, end="tipped"),\n')
TUMBLES = ["design.x_h=0", "design.y_h=-102.5", "design.x_k=15", "design.y_k=-208.75"]  # a fall, tipped on the way
RULE_PROBE = """
import json, sys
import numpy as np
from omegaconf import OmegaConf
from pipeline.cli import compose_config
from pipeline.outputs.events import end_label
from pipeline.sim.describe import describe
from pipeline.sim.jumper import simulate
from pipeline.sim.spec import run_spec
out = []
for engine, design in json.loads(sys.argv[1]):
    outcome, traj = simulate(run_spec(OmegaConf.to_object(compose_config("jump", [f"sim={engine}", *design]))), True)
    q = np.array([*traj.q, traj.q_end])
    out.append({"row": outcome.as_row(), "turn": np.abs(q[-2:, 2] - q[0, 2]).tolist(), "end": end_label(outcome),
                "text": describe(outcome, 200.0, True)})
print(json.dumps(out))
"""


def test_an_outcome_rule_is_one_member_and_one_row(tmp_path):
    """docs/extending.md, "Add an outcome rule", done on a copy of the package (removing the rule is deleting
    the copy): `tipped` ends a tumbling jump at its first state past 90 degrees, in the Python loop (pybullet)
    and MuJoCo's native one alike, as a fall with its own words; a jump that never tips is unchanged."""
    for part in ("pipeline", "conf"):
        shutil.copytree(ROOT / part, tmp_path / part, ignore=shutil.ignore_patterns("__pycache__"))
    rules = tmp_path / "pipeline" / "sim" / "rules.py"
    text = rules.read_text()
    anchors = ('    FELL = "fell"\n', "RULES: tuple[Rule, ...] = (\n", "    Rule(StopReason.TOUCHDOWN_BELOW_THRESHOLD,")
    assert all(text.count(anchor) == 1 for anchor in anchors)
    text = text.replace(anchors[0], anchors[0] + TIPPED_MEMBER).replace(anchors[1], TIPPED_TEST + anchors[1])
    rules.write_text(text.replace(anchors[2], TIPPED_ROW + anchors[2]))
    runs = [(engine, design) for engine in ("pybullet", "mujoco") for design in (TUMBLES, [])]
    probe = subprocess.run([sys.executable, "-c", RULE_PROBE, json.dumps(runs)], capture_output=True, text=True,
                           cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(tmp_path)}, timeout=300)
    assert probe.returncode == 0, probe.stderr
    results = json.loads(probe.stdout.strip().splitlines()[-1])
    for (engine, design), got in zip(runs, results, strict=True):
        before = simulate(jump_spec(f"sim={engine}", *design))[0]  # this package: no such rule
        row = got["row"]
        if not design:  # the default jump never turns that far: bit for bit the same outcome
            assert before.differences(row) == {} and before.stop_reason == "touchdown_below_threshold", engine
            continue
        assert before.stop_reason == "fell" and row["stop_reason"] == "tipped" and row["steps"] < before.steps, engine
        assert got["turn"][0] <= math.pi / 2 < got["turn"][1], engine  # its first state past the limit
        assert (row["category"], row["fell"], row["landed_upright"], got["end"]) == (FELL, True, False, "tipped")
        assert "the trunk turned past 90 degrees in flight (tipped)" in got["text"]
        changed = set(Outcome(**row).differences(before.as_row()))
        assert changed <= {"stop_reason", "t_end", "steps", "max_heel", "max_toe", "height", "max_com"}, changed


SMALL_SEARCH = ["optimize.trials=4", "optimize.rungs=[4,8]", "optimize.batch=4", "robust=quick", "optimize.top=1",
                "optimize.final_runs=8", "optimize.verify=[]", "robust.tolerance_runs=2", "optimize.recordings=0",
                "executor.n_jobs=1", *ONE_ENGINE_STUDY]


def _p_low_by_trial(path: Path, r) -> Path:
    from matplotlib.figure import Figure

    from pipeline.outputs.figures.canvas import save

    fig = Figure(figsize=(6, 3))
    fig.subplots().plot(r.trials["trial"], r.trials["p_low"], ".")
    return save(fig, path)


def test_a_figure_is_one_declared_output_the_writer_draws_and_the_report_cites(tmp_path, monkeypatch):
    """docs/extending.md, "Add a figure": one row of the search's OUTPUTS; a real search's writer draws it,
    optimize.md cites it in the row's section and lists it under Files; every row names fields its results have."""
    from pipeline.cli import check
    from pipeline.config import register_schemas
    from pipeline.outputs.declared import Output
    from pipeline.studies import optimize
    from pipeline.studies.optimize import outputs

    register_schemas()
    cfg = check("optimize", SMALL_SEARCH, writes_run_dir=False)
    figure = Output("p_low_by_trial.png", ("trials",), _p_low_by_trial, outputs.WHAT_MATTERS)
    monkeypatch.setattr(outputs, "OUTPUTS", (*outputs.OUTPUTS, figure))
    optimize.write(tmp_path, optimize.run(cfg, tmp_path, log=lambda _: None))
    assert (tmp_path / "p_low_by_trial.png").stat().st_size > 0
    text = (tmp_path / "optimize.md").read_text()
    cited = text.split(f"## {outputs.WHAT_MATTERS}")[1].split("\n## ")[0]
    assert "`p_low_by_trial.png`" in cited and "`optimize.png`" in cited
    assert "`p_low_by_trial.png`" in text.split(f"## {outputs.FILES}")[1]
    results = {f.name for f in dataclasses.fields(optimize.OptimizeResults)}
    assert all(set(o.fields) <= results for o in outputs.OUTPUTS)


@pytest.mark.parametrize("study, results", [("optimize", "OptimizeResults"), ("margin", "MarginResults"),
                                            ("sensitivity", "SensitivityResults"), ("design", "ProcedureResults"),
                                            ("calibrate", "CalibrationResults"), ("sweep", "SweepResults")])
def test_every_declared_output_is_drawn_from_fields_its_results_have(study, results):
    import importlib

    package = importlib.import_module(f"pipeline.studies.{study}")
    names = {f.name for f in dataclasses.fields(getattr(package, results))}
    declared = importlib.import_module(f"pipeline.studies.{study}.outputs").OUTPUTS
    assert declared and all(set(o.fields) <= names for o in declared), [o.name for o in declared]
    assert len({o.name for o in declared}) == len(declared)  # one declaration per file


def test_a_file_its_results_cannot_give_is_left_out_and_said(tmp_path):
    from pipeline.outputs.declared import NotDrawn, Output, write_outputs

    def cannot(path, results):
        raise NotDrawn("too few trials")

    lines = []
    outputs = (Output("a.png", (), cannot, "Files"), Output("b.txt", (), lambda path, r: path.write_text("b"), "Files"))
    written = write_outputs(tmp_path, outputs, None, lines.append)
    assert [o.name for o in written] == ["b.txt"] and lines == ["a.png not drawn: too few trials"]
    assert not (tmp_path / "a.png").exists() and (tmp_path / "b.txt").read_text() == "b"


STUDY_RESULTS = '''"""The paper's cluster means in this config's engine: the walk-through's toy study."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pipeline.atomic import atomic_write
from pipeline.config import PipelineConfig
from pipeline.outputs.markdown import markdown_table
from pipeline.runs.engines import paper_means_in_engines
from pipeline.sim.spec import run_spec


@dataclass(frozen=True)
class MeansResults:
    cfg: PipelineConfig
    table: pd.DataFrame


def run(cfg: PipelineConfig) -> MeansResults:
    return MeansResults(cfg, paper_means_in_engines({str(cfg.sim.engine): run_spec(cfg).sweep_key()}))


def write(out: Path, r: MeansResults) -> None:
    atomic_write(out / "means.md", lambda tmp: tmp.write_text("# The paper's means\\n\\n" + markdown_table(r.table)))
'''
STUDY_INIT = '''"""The paper's means in one engine (`run`), written as means.md (`write`)."""

from pipeline.studies.means.study import MeansResults, run, write

__all__ = ["MeansResults", "run", "write"]
'''
STUDY_ENTRY = '''"""`python -m pipeline.means [overrides]`: the paper's cluster means in one engine."""

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import cli


def _task(dcfg: DictConfig) -> None:
    from pipeline.studies import means

    means.write(Path(HydraConfig.get().runtime.output_dir), means.run(OmegaConf.to_object(dcfg)))


if __name__ == "__main__":
    cli.run("pipeline", _task)
'''


def _lint(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(Path(sys.executable).parent / "lint-imports")], capture_output=True, text=True,
                          cwd=root, env={**os.environ, "PYTHONPATH": str(root)}, timeout=300)


def test_a_study_is_one_package_with_run_and_write_and_one_entry_point(tmp_path):
    """docs/extending.md, "Add a study", done on a copy of the package: the package, its entry point and their
    names in the layer contracts; the entry point runs it, and a study that imports another breaks the layers."""
    for part in ("pipeline", "conf"):
        shutil.copytree(ROOT / part, tmp_path / part, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    study = tmp_path / "pipeline" / "studies" / "means"
    study.mkdir()
    (study / "__init__.py").write_text(STUDY_INIT)
    (study / "study.py").write_text(STUDY_RESULTS)
    (tmp_path / "pipeline" / "means.py").write_text(STUDY_ENTRY)
    project = (tmp_path / "pyproject.toml").read_text()
    for anchor, name in (('"__main__ | jump', '"__main__ | means | jump'),
                         ('layers = ["sweep | ', 'layers = ["means | sweep | ')):
        assert anchor in project
        project = project.replace(anchor, name, 1)
    (tmp_path / "pyproject.toml").write_text(project)
    lint = _lint(tmp_path)
    assert lint.returncode == 0, lint.stdout
    done = subprocess.run([sys.executable, "-m", "pipeline.means", "sim=mujoco", "hydra.run.dir=run"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert done.returncode == 0, done.stderr
    assert "paper cluster" in (tmp_path / "run" / "means.md").read_text()
    (study / "study.py").write_text(STUDY_RESULTS + "\nfrom pipeline.studies.sweep import SweepResults  # noqa\n")
    assert _lint(tmp_path).returncode != 0  # a study that imports another: the studies are not independent
