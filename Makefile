# Quick start: `make demo` (sets up and runs the main job), `make test` (the test suite).
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3
PIP := $(VENV)/bin/pip install -q -c constraints.txt

.PHONY: setup demo test unit lint bench paper lock docs compiled

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(PIP) -e '.[dev]'
	# MAVProxy, a real ground station the tests fly against, without its dependencies: its
	# metadata requires vtk, opencv-python, quantized-mesh-tile and matplotlib on every Linux
	# (about 1.4 GB, its GUI), so it cannot be an extra; its runtime needs (pyserial,
	# pynmeagps, defusedxml) come with the [test] extra.
	$(PIP) --no-deps mavproxy
	touch $@

demo: setup
	$(PY) -m tools.demo

# The unit layer on two worker processes, each test file kept on one (its module fixtures are
# made once): its tests start no vehicle, claim their ports and instances, and write only under
# their own tmp_path, so they share nothing but the cores.
UNIT_WORKERS ?= 2
UNIT := $(VENV)/bin/pytest -n $(UNIT_WORKERS) --dist loadfile tests/unit

# The whole suite: lint, then every layer, listing the 25 slowest tests of each (the suite's
# budget is ten minutes): the unit layer in parallel, then the process and client layers one
# test at a time (they fly in real time or lockstep against the machine's cores). Both run
# even if the first fails. pytest exits 5 when it collects no test; that is not a failure.
test: setup
	$(VENV)/bin/ruff check .
	$(UNIT) --durations=25; unit=$$?; \
	$(VENV)/bin/pytest --durations=25 tests/process tests/clients; rest=$$?; \
	for rc in $$unit $$rest; do \
		if [ $$rc -eq 5 ]; then echo "no tests collected"; elif [ $$rc -ne 0 ]; then exit $$rc; fi; \
	done

# The fast layer alone (no processes, under a minute).
unit: setup
	$(UNIT)

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: setup
	$(PY) -m tools.bench_closed_loop
	$(PY) -m tools.bench_lockstep
	$(PY) -m tools.bench_realtime --seconds 60
	$(PY) -m tools.bench_campaign

# Optional: the scalar core compiled by mypyc into build/compiled (needs a C compiler). sitl and
# the paper tools take it while it is of the current sources (AUV_COMPILED=0: the pure modules).
compiled: setup
	$(PIP) mypy==2.4.1
	$(PY) -m kernels.compiled

paper: setup
	$(PY) -m tools.paper_results --markdown docs/paper-results.md

docs: setup
	$(PY) -m tools.parameter_docs > docs/parameters.md
	$(PY) -m tools.interface_docs

# Re-pin constraints.txt from a fresh venv of the newest releases the bounds allow.
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/pip install -q -e '.[dev]' && .venv-lock/bin/pip install -q --no-deps mavproxy
	{ head -2 constraints.txt; .venv-lock/bin/pip freeze --exclude-editable; } > constraints.new && mv constraints.new constraints.txt
	rm -rf .venv-lock
