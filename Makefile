# jumpwire: `make test` and `make reproduce` each install what they need into .venv/.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: system-deps install test test-slow reproduce demo smoke engines bench view lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev,dask,mujoco]"
	touch $(STAMP)

install: $(STAMP)

# ODE (the paper's engine) has no PyPI wheel: Debian's python3-pyode, importable from CPython 3.11.
system-deps:
	@dpkg -s python3-pyode >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-pyode; \
	  else echo "ODE tests need Debian's python3-pyode: sudo apt-get install python3-pyode" >&2; exit 1; fi; }

test: $(STAMP) system-deps
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports
	$(PY) -m pytest -q

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

reproduce: $(STAMP)
	$(PY) -m pipeline grid=paper

demo: $(STAMP)
	$(PY) -m pipeline grid=coarse

smoke: $(STAMP)
	$(PY) -m pipeline grid=smoke

.PHONY: robust
robust: $(STAMP)  # the robust stage (and the whole study) on the paper grid in MuJoCo
	$(PY) -m pipeline grid=paper sim=mujoco

engines: $(STAMP)
	$(PY) -m pipeline.compare grid=coarse

bench: $(STAMP)
	PYTHONPATH=. $(PY) benchmarks/step_cost.py
	PYTHONPATH=. $(PY) benchmarks/sweep_speed.py
	PYTHONPATH=. $(PY) benchmarks/engine_cost.py
	PYTHONPATH=. $(PY) benchmarks/convergence.py
	PYTHONPATH=. $(PY) benchmarks/solver_iterations.py

view: $(STAMP)
	$(PY) -m pipeline.view

lint: $(STAMP)
	$(PY) -m ruff check .
	$(VENV)/bin/lint-imports

clean:
	rm -rf $(VENV) outputs multirun .cache
