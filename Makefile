# Quick start: `make demo` (sets up and runs the main job), `make test` (the test suite).
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3

.PHONY: setup demo test lint bench paper

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -e '.[dev]'
	# Real ground stations the tests fly against. MAVProxy without its GUI dependencies
	# (about 1.4 GB of them): its own runtime needs are these three.
	$(VENV)/bin/pip install -q --no-deps mavproxy==1.8.75 pyserial==3.5 pynmeagps==1.1.8 defusedxml==0.7.1
	touch $@

demo: setup
	$(PY) -m tools.demo

# pytest exits 5 when it collects no test; that is not a failure of the suite.
test: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "no tests collected"; exit 0; fi; exit $$rc

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: setup
	$(PY) -m tools.bench_closed_loop
	$(PY) -m tools.bench_lockstep
	$(PY) -m tools.bench_realtime --seconds 60

paper: setup
	$(PY) -m tools.paper_results --markdown docs/paper-results.md
