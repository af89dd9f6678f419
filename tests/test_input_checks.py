"""Input that cannot work is one line and exit status 2 before anything runs, in every entry point: keys the
schema does not know (with or without Hydra's `+`/`++`), directories and files that cannot be used, rules
between keys (named as typed), an unreachable scheduler; paths Hydra reads only quoted work, files get the
umask's mode, `--help` says what each entry point costs; folders named like an engine's library in the
working directory do not shadow it."""

from __future__ import annotations

import concurrent.futures
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
FAST = ["grid=smoke", "replay.enabled=false", "stability.factors=[]"]


def entry(module: str, *args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env={**os.environ, "PYTHONPATH": str(ROOT)})


def assert_one_line_error(result: subprocess.CompletedProcess, *named: str) -> str:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, (result.args, result.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("error: "), (result.args, result.stderr)
    assert all(n in lines[0] for n in named), (result.args, lines[0])
    assert "Traceback" not in result.stderr and not result.stdout, result.args
    return lines[0]


def run_all(cases: list[tuple[str, list[str]]], cwd_for) -> list[subprocess.CompletedProcess]:
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        return list(pool.map(lambda k: entry(cases[k][0], *cases[k][1], cwd=cwd_for(k)), range(len(cases))))


# 3. A key the schema does not know is an error, also when Hydra's `+` or `++` would add it.

UNKNOWN = [  # (config, overrides, the one line names)
    ("jump", ["sim.dtt=3"], "sim.dtt=3: sim has no key dtt (did you mean sim.dt?)"),
    ("jump", ["+sim.dtt=3"], "sim.dtt=3: sim has no key dtt (did you mean sim.dt?)"),
    ("jump", ["++sim.dtt=3"], "sim.dtt=3: sim has no key dtt (did you mean sim.dt?)"),
    ("jump", ["+foo=1"], "foo=1: the config has no key foo (its keys: robot, actuator, tendon, sim, outcome, design, "
                        "jump)"),
    ("jump", ["+robot.thigh.masss=3"], "robot.thigh.masss=3: robot.thigh has no key masss (did you mean "
                                       "robot.thigh.mass?)"),
    ("jump", ["robot.thigh.heigth=120"], "robot.thigh.heigth=120: robot.thigh has no key heigth (did you mean "
                                         "robot.thigh.height?)"),
    ("jump", ["robot.thig.height=120"], "robot.thig.height=120: robot has no key thig (did you mean robot.thigh?)"),
    ("jump", ["sim=mujoco", "+sim.mujoco.warmstar=true"], "sim.mujoco.warmstar=true: sim.mujoco has no key warmstar "
                                                          "(did you mean sim.mujoco.warmstart?)"),
    ("pipeline", ["+grid.stepp=3"], "grid.stepp=3: grid has no key stepp (did you mean grid.step?)"),
    ("pipeline", ["++cluster.n_clusterz=2"], "cluster.n_clusterz=2: cluster has no key n_clusterz (did you mean "
                                             "cluster.n_clusters?)"),
    ("pipeline", ["-m", "+sim.dtt=1,2"], "sim has no key dtt (did you mean sim.dt?)"),
    ("pipeline", ["+compare.enginez=[ode]"], "compare.enginez=[ode]: compare has no key enginez (did you mean "
                                             "compare.engines?)"),
    ("jump", ["robot.thigh=3"], "robot.thigh=3: robot.thigh is a section of keys (width, depth, height, mass), not one "
                                "value: set one of them, e.g. robot.thigh.width=..."),
    ("jump", ["~robot.thigh"], "~robot.thigh: robot.thigh cannot be deleted: the schema needs it"),
    ("pipeline", ["grid.x_h=3"], "grid.x_h=3: grid.x_h is a list: write it in brackets, e.g. grid.x_h=[...]"),
]


@pytest.mark.parametrize(("config", "args", "named"), UNKNOWN)
def test_unknown_keys_are_rejected_with_or_without_plus(config, args, named, tmp_path):
    from pipeline.cli import UsageError, check

    with pytest.raises(UsageError) as err:
        check(config, [*args, f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'out'}"]
              if config == "pipeline" else args, writes_run_dir=config == "pipeline")
    assert named in str(err.value) and "\n" not in str(err.value)
    assert not re.search(r"[A-Z]\w*(Config|Settings)\b", str(err.value))  # no schema class names
    assert not list(tmp_path.iterdir())


def test_every_entry_point_rejects_a_plus_key_in_one_line(tmp_path):
    cases = [("pipeline.jump", ["+sim.dtt=3"]), ("pipeline", ["+grid.stepp=3"]),
             ("pipeline.compare", ["++compare.enginez=[ode]"])]
    for result in run_all(cases, lambda k: tmp_path):
        assert_one_line_error(result, " has no key ", "(did you mean ")
    assert not list(tmp_path.iterdir())  # nothing started


def test_plus_plus_on_a_known_key_still_overrides(tmp_path):
    result = entry("pipeline.jump", "++sim.dt=0.002", "sim.max_time=0.05", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "dt 2 ms" in result.stdout


def test_unknown_keys_found_in_a_composed_config():
    from pipeline.cli import compose_config, unknown_keys

    assert unknown_keys(compose_config("pipeline", [])) == []
    composed = compose_config("pipeline", ["+sim.ode.erpp=1", "+zz=1", "++grid.max_designs=3"])
    assert unknown_keys(composed) == ["sim.ode.erpp", "zz"]


# 4. Directories that cannot be used are named before anything runs.

def test_unusable_directories_are_one_line_before_anything_runs(tmp_path):
    from pipeline.cli import UsageError, check

    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    good = {"cache_dir": f"cache_dir={tmp_path / 'cache'}", "hydra.run.dir": f"hydra.run.dir={tmp_path / 'out'}",
            "hydra.sweep.dir": f"hydra.sweep.dir={tmp_path / 'out'}"}
    cases = [
        ([f"cache_dir={blocker}"], f"cache_dir={blocker}: is a file, not a directory"),
        ([f"cache_dir={blocker}/sub"], f"cache_dir={blocker}/sub: {blocker} is a file, not a directory"),
        (["cache_dir=/proc/jw"], "cache_dir=/proc/jw: cannot create a directory in /proc"),
        ([f"hydra.run.dir={blocker}/run"], f"hydra.run.dir={blocker}/run: {blocker} is a file"),
        ([f"hydra.run.dir={blocker}"], f"hydra.run.dir={blocker}: is a file, not a directory"),
        (["-m", "sim.dt=0.001,0.002", f"hydra.sweep.dir={blocker}/x"], f"hydra.sweep.dir={blocker}/x: {blocker} is"),
    ]
    for args, named in cases:
        given = {a.split("=", 1)[0] for a in args}
        with pytest.raises(UsageError, match=re.escape(named)):
            check("pipeline", [*FAST, *args, *(v for k, v in good.items() if k not in given)])
    with pytest.raises(UsageError, match=re.escape(f"hydra.run.dir={blocker}/run: {blocker} is a file")):
        check("jump", [f"hydra.run.dir={blocker}/run"], writes_run_dir=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]  # nothing created, nothing left behind


def test_every_entry_point_names_an_unusable_directory_in_one_line(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    cases = [("pipeline", [*FAST, f"cache_dir={blocker}/sub", f"hydra.run.dir={tmp_path / 'out'}"]),
             ("pipeline.compare", [*FAST, f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={blocker}/run"]),
             ("pipeline.jump", [f"hydra.run.dir={blocker}/run"])]
    named = [f"cache_dir={blocker}/sub: {blocker} is a file", f"hydra.run.dir={blocker}/run: {blocker} is a file",
             f"hydra.run.dir={blocker}/run: {blocker} is a file"]
    for result, name in zip(run_all(cases, lambda k: tmp_path), named, strict=True):
        assert_one_line_error(result, name)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


def test_unusable_dir_reasons(tmp_path):
    from pipeline.cli import unusable_dir

    (tmp_path / "f").write_text("")
    assert unusable_dir(tmp_path) is None and unusable_dir(tmp_path / "new" / "deeper") is None
    assert unusable_dir(tmp_path / "f") == "is a file, not a directory"
    assert unusable_dir(tmp_path / "f" / "x" / "y") == f"{tmp_path / 'f'} is a file, not a directory"
    assert unusable_dir("/proc/jumpwire").startswith("cannot create a directory in /proc (")
    assert unusable_dir(tmp_path / "f", write=False) == "is a file, not a directory"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f"]


# 7. Folders named like an engine's library in the working directory do not shadow it.

@pytest.fixture
def impostors(tmp_path) -> Path:
    """A working directory with an empty `ode/`, a `mujoco/` package and a `pybullet.py` that would
    fail loudly if imported."""
    (tmp_path / "ode").mkdir()
    (tmp_path / "mujoco").mkdir()
    (tmp_path / "mujoco" / "__init__.py").write_text("raise RuntimeError('the impostor mujoco was imported')\n")
    (tmp_path / "pybullet.py").write_text("raise RuntimeError('the impostor pybullet was imported')\n")
    return tmp_path


def test_one_jump_in_each_engine_beside_impostor_folders(impostors):
    runs = [("pipeline.jump", [f"sim={e}", "sim.max_time=0.3"]) for e in ("ode", "mujoco", "pybullet")]
    for result, (_, args) in zip(run_all(runs, lambda k: impostors), runs, strict=True):
        assert result.returncode == 0, (args, result.stderr[-2000:])
        assert f"engine {args[0][4:]}," in result.stdout and "Traceback" not in result.stderr


@pytest.mark.slow  # a sweep as a process in two workers; one jump per engine beside the folders by default
def test_ode_sweep_in_workers_beside_an_ode_folder(impostors):
    """The run directory itself is `ode/...`; two chunks of 8 designs run in two loky workers."""
    result = entry("pipeline", *FAST, "grid.step=30", "sim=ode", "chunk_size=8", "executor.n_jobs=2", "robust=off",
                   "cache_dir=cache", "hydra.run.dir=ode/run", cwd=impostors)
    assert result.returncode == 0, result.stderr[-3000:]
    outcomes = pd.read_parquet(impostors / "ode" / "run" / "outcomes.parquet")
    assert len(outcomes) == 16 and "engine_crash" not in set(outcomes["category"])
    means = pd.read_csv(impostors / "ode" / "run" / "paper_means_in_engines.csv")
    assert not means["category"].str.startswith("unavailable").any()  # all three engines loaded


def test_a_library_found_only_in_the_working_directory_is_one_line(tmp_path, monkeypatch):
    from pipeline.config import ENGINES, Engine
    from pipeline.sim import libraries

    (tmp_path / "jwfakeengine").mkdir()
    monkeypatch.chdir(tmp_path)
    for name in ("jwfakeengine", "jwnotanywhere"):  # an engine row whose library is nowhere installed
        monkeypatch.setitem(ENGINES, name, Engine(name, "pipeline.sim.engine.pybullet_engine", "PyBulletEngine", None,
                                                  name, f"pip install {name}", lambda: "0"))
    monkeypatch.setattr(libraries, "LIBRARIES", (*libraries.LIBRARIES, "jwfakeengine", "jwnotanywhere"))
    assert libraries.library_problem("jwfakeengine") == (
        "sim.engine=jwfakeengine: cannot import jwfakeengine: no installed module named 'jwfakeengine' "
        "(./jwfakeengine in the working directory is not it); pip install jwfakeengine")
    assert "no module named 'jwnotanywhere'" in libraries.library_problem("jwnotanywhere")
    assert libraries.library_problem("pybullet") is None and libraries.library_problem("ode") is None


# 8. Files are written with the mode the umask allows.

def test_written_files_get_the_mode_the_umask_allows(tmp_path):
    """atomic_write's temporary file is 0600; the file it renames into place is as open() would make it."""
    script = "from pathlib import Path; from pipeline.atomic import atomic_write; import sys; " \
             "atomic_write(Path(sys.argv[1]), lambda tmp: tmp.write_text('x'))"
    for umask, mode in ((0o027, 0o640), (0o002, 0o664), (0o077, 0o600)):
        path = tmp_path / f"{umask:o}.txt"
        done = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(ROOT)}, preexec_fn=lambda u=umask: os.umask(u))
        assert done.returncode == 0, done.stderr
        assert path.stat().st_mode & 0o777 == mode, (oct(umask), oct(path.stat().st_mode))


# 9. A rule between keys names the key the user typed, and the value as typed.

NAMED = [  # (config, overrides, the line)
    ("calibrate", ["unknowns.friction.high=-5"], "unknowns.friction.high=-5: must be above unknowns.friction.low=0.4"),
    ("calibrate", ["unknowns.friction.low=2"], "unknowns.friction.low=2: must be below unknowns.friction.high=1.2"),
    ("calibrate", ["unknowns.friction.choices=[1,2]"], "unknowns.friction.choices=[1,2]: an unknown needs either low"),
    ("pipeline", ["robust.max_runs=300"], "robust.max_runs=300: must be <= robust.refine_runs=128"),
    ("pipeline", ["robust=fixed_dt", "robust.max_runs=300"], "robust.max_runs=300: must be <= robust.refine_runs=256"),
    ("pipeline", ["robust=fixed_dt", "robust.first_runs=80"], "robust.first_runs=80: must be <= robust.max_runs=64"),
    ("pipeline", ["robot.stop_upper_deg=[-10,0,140]"], "robot.stop_upper_deg[0]=-10.0: must be above "
                                                       "robot.stop_lower_deg[0]=0"),
    ("pipeline", ["robot.crouch_deg.0=130"], "robot.crouch_deg.0=130: must lie within the stops [0, 120]"),
    ("pipeline", ["robot.stop_upper_deg.0=100"], "robot.stop_upper_deg.0=100: must be >= robot.crouch_deg[0]=120"),
    ("pipeline", ["grid.step=7"], "grid.step=7: leaves 30 of grid.x_h=[0.0, 30.0] off the grid"),
    ("pipeline", ["grid.x_h=[0,31]"], "grid.x_h=[0,31]: 31 is not on the grid 0 + k x grid.step=1.5"),
    ("pipeline", ["grid.max_designs=10"], "grid.max_designs=10: is below the 194,481 designs of grid.step=1.5"),
    ("pipeline", ["sim=mujoco", "sim.restitution=0.3"], "sim.restitution=0.3: must be 0 with sim.engine=mujoco"),
    ("pipeline", ["stability.factors=[4,2]"], "stability.factors=[4,2]: must be a list of divisors of sim.dt, each "
                                              ">= 2, in increasing order"),
    ("pipeline", ["robust.dt_factors=[2,1]"], "robust.dt_factors=[2,1]: must list at least 1 divisor of sim.dt"),
    ("calibrate", ["calibrate.rerun_step=7"], "calibrate.rerun_step=7: leaves 30 of grid.x_h=[0.0, 30.0] off"),
    ("calibrate", ["calibrate.rerun_step=0.1"], "calibrate.rerun_step=0.1: gives 8,208,541,201 designs, more than"),
    ("calibrate", ["calibrate.setting_file=x.yaml"], "calibrate.setting_file=x.yaml: is read only with "
                                                     "calibrate.evaluate=true"),
    ("calibrate", ["calibrate.evaluate=true", "calibrate.start_from=x.yaml"], "calibrate.start_from=x.yaml: starts"),
    ("calibrate", ["calibrate.search=[ode_erp]"], "calibrate.search=[ode_erp]: ode_erp: sim.engine=mujoco does not "
                                                  "read it (unknowns.ode_erp.engine=ode)"),
    ("calibrate", ["sim=ode", "calibrate.search=[hardness]"], "calibrate.search=[hardness]: hardness: sim.engine=ode"),
    ("calibrate", ["calibrate.storage=runs/c.db"], "calibrate.storage=runs/c.db: must be a file name without a"),
    ("sensitivity", ["sensitivity.levels=3"], "sensitivity.levels=3: must be an even number >= 2"),
    # what an unknown names: a value of a sweep's config, and ranges and choices that key accepts
    ("calibrate", ["unknowns.friction.key=sim.frictionn"], "unknowns.friction.key=sim.frictionn: names no key"),
    ("calibrate", ["unknowns.friction.key=sim"], "unknowns.friction.key=sim: names a group of keys, not one value"),
    ("calibrate", ["unknowns.friction.key=calibrate.trials"], "unknowns.friction.key=calibrate.trials: names a "
                                                              "setting of the studies"),
    ("calibrate", ["unknowns.friction.low=-1"], "unknowns.friction.low=-1: sim.friction=-1.0: must be >= 0"),
    ("calibrate", ["unknowns.tendon.choices=[wire,nonsense]"], "unknowns.tendon.choices=[wire,nonsense]: holds "
                                                               "nonsense, not a value of tendon.model"),
    ("calibrate", ["unknowns.hardness.engine=ode"], "unknowns.hardness.engine=ode: must be mujoco: "
                                                    "unknowns.hardness.key=sim.mujoco.solref_timeconst is read by"),
    ("calibrate", ["unknowns=nope"], "unknowns=nope: no conf/unknowns/nope.yaml (available: plausible)"),
    ("pipeline", ["unknowns=plausible"], "unknowns=plausible: Could not override 'unknowns'. No match in the defaults"),
    ("jump", ["sim.dt=0.001,0.002"], "sim.dt=0.001,0.002: a comma list sweeps its values, one run each, which "
                                     "needs -m (--multirun)"),
]


@pytest.mark.parametrize(("config", "args", "named"), NAMED, ids=[" ".join(a) for _, a, _ in NAMED])
def test_the_line_names_the_key_and_value_typed(config, args, named, tmp_path):
    from pipeline.cli import UsageError, check

    base = [] if config == "jump" else [f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'out'}"]
    with pytest.raises(UsageError) as err:
        check(config, [*base, *args], writes_run_dir=config != "jump")
    assert str(err.value).startswith(named) and "\n" not in str(err.value), str(err.value)


def test_compare_needs_two_runs_to_compare(tmp_path):
    from pipeline.cli import UsageError, check
    from pipeline.compare import check_inputs

    base = [f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'out'}", "grid=smoke"]
    for args, named in ((["compare.engines=[]"], "compare.engines=[]: must list at least one engine"),
                        (["compare.engines=[mujoco]", "compare.dts=[0.001]"], "compare.engines=[mujoco]: needs two "
                                                                               "engines to compare at one timestep")):
        with pytest.raises(UsageError, match=re.escape(named)):
            check("pipeline", [*base, *args], check_inputs)
    assert check("pipeline", [*base, "compare.engines=[]"]) is not None  # the sweep itself runs with none


# 10. Files the run reads are checked before anything runs: there, a file, YAML, a valid setting.

def test_setting_files_are_read_and_checked_before_anything_runs(tmp_path, monkeypatch):
    from pipeline.calibrate import check_inputs
    from pipeline.cli import UsageError, check

    monkeypatch.chdir(tmp_path)  # a relative path is resolved against the working directory

    (tmp_path / "a_dir").mkdir()
    (tmp_path / "broken.yaml").write_text("sim: {dt: [\n")
    (tmp_path / "bad.yaml").write_text("sim: {dt: -1}\n")
    (tmp_path / "unknown.yaml").write_text("sim: {dtt: 1}\n")
    base = [f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'out'}"]
    for path, says in (("missing.yaml", f"no such file ({tmp_path / 'missing.yaml'})"),
                       ("a_dir", "is a directory, not a file"),
                       ("broken.yaml", "not valid YAML: expected the node content, but found '<stream end>' (line 2"),
                       ("bad.yaml", "sim.dt=-1.0: must be in (0, 0.01] s"),
                       ("unknown.yaml", "sim.dtt: sim has no key dtt (did you mean sim.dt?)")):
        for key, extra in (("calibrate.start_from", []), ("calibrate.setting_file", ["calibrate.evaluate=true"])):
            typed = f"{key}={path}" if path == "missing.yaml" else f"{key}={tmp_path / path}"
            with pytest.raises(UsageError) as err:
                check("calibrate", [*base, *extra, typed], check_inputs)
            assert str(err.value).startswith(f"{typed}: {says}"), str(err.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_dir", "bad.yaml", "broken.yaml", "unknown.yaml"]


# 11. An unreachable or foreign dask scheduler is one line within a few seconds.

def test_an_unreachable_scheduler_is_one_line_within_seconds(tmp_path):
    import socket
    import threading
    import time

    from pipeline.cli import UsageError, check

    closed = socket.socket()
    closed.bind(("127.0.0.1", 0))
    port = closed.getsockname()[1]
    closed.close()  # nothing listens there now
    foreign = socket.create_server(("127.0.0.1", 0))  # answers, but not as a dask scheduler

    def answer() -> None:
        with foreign:
            conn, _ = foreign.accept()
            with conn:
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" * 4)
                time.sleep(1)

    threading.Thread(target=answer, daemon=True).start()
    base = [f"cache_dir={tmp_path / 'cache'}", f"hydra.run.dir={tmp_path / 'out'}", "grid=smoke", "executor=dask"]
    for address, says in ((f"tcp://127.0.0.1:{port}", "Timed out trying to connect"),
                          (f"tcp://127.0.0.1:{foreign.getsockname()[1]}", "not a dask scheduler")):
        start = time.monotonic()
        with pytest.raises(UsageError) as err:
            check("pipeline", [*base, f"executor.address={address}"])
        assert time.monotonic() - start < 10
        message = str(err.value)
        assert message.startswith(f"executor.address={address}: no dask scheduler reachable (") and says in message
        assert "\n" not in message, message


# 12. Paths Hydra's grammar reads only quoted (letters outside ASCII, signs) simply work.

def test_paths_hydra_reads_only_quoted_are_quoted():
    from pipeline.cli.overrides import quoted

    assert quoted(["hydra.run.dir=/tmp/rün", "cache_dir=/tmp/c#1 (x)", "design.x_h=ü", "sim.dt=0.001,0.002",
                   "-m", "grid=smoke", "calibrate.start_from=it's.yaml"]) == [
        "hydra.run.dir='/tmp/rün'", "cache_dir='/tmp/c#1 (x)'", "design.x_h='ü'", "sim.dt=0.001,0.002", "-m",
        "grid=smoke", 'calibrate.start_from="it\'s.yaml"']


@pytest.mark.slow  # a sweep and a replay as processes
def test_a_run_directory_with_letters_outside_ascii_works_end_to_end(tmp_path):
    where = tmp_path / "ünï cödé"
    run, cache = where / "rün (1)", where / "cäche#1"
    done = entry("pipeline", "grid=smoke", "grid.step=30", "sim=mujoco", "robust=off", "stability.factors=[]",
                 "replay.enabled=false", f"hydra.run.dir={run}", f"cache_dir={cache}", cwd=tmp_path, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert (run / "report.md").is_file() and any(cache.iterdir())
    umask = os.umask(0o022)
    os.umask(umask)
    written = [run / "report.md", run / "outcomes.parquet", next(cache.glob("chunks/*/*.parquet"))]
    assert {oct(p.stat().st_mode & 0o777) for p in written} == {oct(0o666 & ~umask)}  # as open() would make them
    design = str(int(pd.read_parquet(run / "outcomes.parquet").query("category == 'too_low'")["design_id"].iloc[0]))
    again = entry("pipeline.replay_design", str(run), design, cwd=tmp_path)
    assert again.returncode == 0 and "outcome matches the sweep's table" in again.stdout, again.stderr[-2000:]


# 13. Every Hydra entry point's --help says what it does, what it costs and an example; the two studies
#     start only when asked.

HYDRA_ENTRIES = ["pipeline", "pipeline.jump", "pipeline.compare", "pipeline.calibrate", "pipeline.sensitivity"]


def test_help_says_what_it_does_costs_and_an_example(tmp_path):
    for module, result in zip(HYDRA_ENTRIES, run_all([(m, ["--help"]) for m in HYDRA_ENTRIES], lambda k: tmp_path),
                              strict=True):
        assert result.returncode == 0 and not result.stderr, (module, result.stderr[-2000:])
        text = result.stdout
        assert text.startswith(f"python -m {module} ") and "Cost" in text and f"\n  python -m {module} " in text
        assert "--hydra-help" in text and "--cfg job" in text
    assert not list(tmp_path.iterdir())


def test_the_studies_start_only_when_asked(tmp_path):
    cases = [(m, args) for m in ("pipeline.calibrate", "pipeline.sensitivity")
             for args in ([], ["--default-study", f"cache_dir={tmp_path / 'cache'}", "--cfg", "job"])]
    results = run_all(cases, lambda k: tmp_path)
    for (module, args), result in zip(cases, results, strict=True):
        if not args:  # the help on stdout, one line on stderr, nothing run
            assert result.returncode == 2 and "Cost of the default study" in result.stdout, result.stderr
            assert result.stderr.startswith("error: no overrides: ") and result.stderr.count("\n") == 1
        else:  # the flag is taken off before Hydra sees it: the composed config is printed
            assert result.returncode == 0 and "calibrate:" in result.stdout, (module, result.stderr[-2000:])
    assert not list(tmp_path.iterdir())
