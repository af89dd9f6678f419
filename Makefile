# jumpwire: every target installs what it needs into .venv/, from requirements.lock (`make lock` refreshes it).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
LOCK := requirements.lock
# The venv is named by the content of the lock and pyproject.toml, not their dates: a fresh clone finds an
# existing venv up to date, a changed lock builds a new one.
STAMP := $(VENV)/.installed-$(shell cat pyproject.toml $(LOCK) | sha256sum | cut -c1-16)

.PHONY: system-deps install lock test test-slow reproduce reproduce-mujoco optimize build demo smoke engines bench view view-best lint clean

# Every dependency (all extras) at the exact version and hashes of the lock, on a venv cleared first so
# nothing else lingers; then the project itself, editable, without resolving anything again.
$(STAMP):
	$(PYTHON) -m venv --clear $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --require-hashes -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

# Refresh the lock: the newest versions pyproject.toml allows, for CPython 3.11 (CI's Python), with hashes.
lock: $(STAMP)
	$(VENV)/bin/uv pip compile pyproject.toml --all-extras --generate-hashes --upgrade --python-version 3.11 \
	  --custom-compile-command "make lock" --quiet -o $(LOCK)

# ODE (the paper's engine) has no PyPI wheel: Debian's python3-pyode, importable from CPython 3.11.
system-deps:
	@dpkg -s python3-pyode >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-pyode; \
	  else echo "ODE tests need Debian's python3-pyode: sudo apt-get install python3-pyode" >&2; exit 1; fi; }

# The suite runs on every core (pytest-xdist; an idle worker takes tests queued for the other, so neither waits at
# the end); the slow checks have their own target. The package and the tests are byte-compiled first: where
# PYTHONDONTWRITEBYTECODE is set, every worker process would compile them again.
test: $(STAMP) system-deps
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports
	$(PY) -m compileall -q -j 0 pipeline tests
	$(PY) -m pytest -q -n auto --dist worksteal

test-slow: $(STAMP) system-deps
	$(PY) -m compileall -q -j 0 pipeline tests
	$(PY) -m pytest -q -n auto --dist worksteal -m slow

reproduce: $(STAMP)
	$(PY) -m pipeline grid=paper

demo: $(STAMP)
	$(PY) -m pipeline grid=coarse

# The first look: the whole study on 81 designs in MuJoCo where the paper grid's successes are
# (conf/grid/first_look.yaml), its robust stage small, fewer re-runs (the grid is one neighbourhood already)
# and recordings: about 20 s.
smoke: $(STAMP)
	$(PY) -m pipeline grid=first_look sim=mujoco robust=quick stability.neighbourhood=0 replay.max_successes=3 \
	  replay.failures_per_kind=1

reproduce-mujoco: $(STAMP)  # the whole study, robust stage included, on the paper grid in MuJoCo
	$(PY) -m pipeline grid=paper sim=mujoco

optimize: $(STAMP) system-deps  # search for a robot a builder can make: its tolerances, judged in MuJoCo, pybullet and ODE
	$(PY) -m pipeline.optimize $(or $(ARGS),--default-study)

build: $(STAMP)  # the build kit of the robot for the paper's cylinder (conf/optimized/builder_stroke30.yaml)
	$(PY) -m pipeline.build $(or $(ARGS),+optimized=builder_stroke30 robust=builder)

engines: $(STAMP)
	$(PY) -m pipeline.compare grid=coarse

# Every script in benchmarks/ (helpers.py is shared code), at a size that fits a few minutes each.
bench: $(STAMP)
	PYTHONPATH=. $(PY) benchmarks/step_cost.py 100
	PYTHONPATH=. $(PY) benchmarks/sweep_speed.py 1000
	PYTHONPATH=. $(PY) benchmarks/engine_cost.py 100
	PYTHONPATH=. $(PY) benchmarks/convergence.py
	PYTHONPATH=. $(PY) benchmarks/solver_iterations.py 40
	PYTHONPATH=. $(PY) benchmarks/mujoco_floor.py 50 3
	PYTHONPATH=. $(PY) benchmarks/mujoco_physics_check.py 50
	PYTHONPATH=. $(PY) benchmarks/robust_cost.py 300 2 200
	PYTHONPATH=. $(PY) benchmarks/robust_seeds.py screen grid=smoke sim=mujoco
	PYTHONPATH=. $(PY) benchmarks/kit_models.py
	PYTHONPATH=. $(PY) benchmarks/drake_cost.py 100
	PYTHONPATH=. $(PY) benchmarks/drake_settings.py
	PYTHONPATH=. $(PY) benchmarks/drake_judge.py means
	PYTHONPATH=. $(PY) benchmarks/search_engines_cost.py 8 pybullet robust=builder

view: $(STAMP)
	$(PY) -m pipeline.view

# The shipped winner's jump (conf/optimized/best.yaml), recorded and opened; ARGS for more overrides (sim=mujoco).
VIEW_BEST := outputs/jump/view-best
view-best: $(STAMP)
	$(PY) -m pipeline.jump +optimized=best jump.record=true hydra.run.dir=$(VIEW_BEST) $(ARGS)
	$(PY) -m pipeline.view $(VIEW_BEST)/jump.rrd

lint: $(STAMP)
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports

clean:
	rm -rf $(VENV) outputs multirun .cache

# The studies of the paper's unknowns (conf/unknowns). Optuna and SALib come with the `dev` extra (the lock).
.PHONY: sensitivity calibrate

# Morris screening of the unknowns (MuJoCo, 7.5 mm grid): outputs/sensitivity/<overrides>/sensitivity.md.
# Without ARGS the default study (--default-study; `python -m pipeline.sensitivity --help` gives its cost).
sensitivity: $(STAMP)
	$(PY) -m pipeline.sensitivity $(or $(ARGS),--default-study)

# Optuna calibration against Table 2 (MuJoCo, 5 mm grid); the same command again resumes the study.
# Without ARGS the default study (--default-study: its re-runs on the paper grid take longest, see --help).
# A small budget (its re-runs on half its grid's step): make calibrate ARGS="grid=smoke calibrate.trials=5"
calibrate: $(STAMP)
	$(PY) -m pipeline.calibrate $(or $(ARGS),--default-study)

# Mutation testing (mutmut, config in pyproject.toml): the modules that decide an answer against their fast
# tests, niced; ARGS picks mutants, e.g. make mutate ARGS='"pipeline.sim.rules*"'. Results: mutmut results.
.PHONY: mutate
mutate: $(STAMP)
	nice -n 10 $(VENV)/bin/mutmut run --max-children 1 $(ARGS)
