"""The compiled modules are chosen only when built, say which form runs, and fly the pure
modules' floats (each case in a fresh interpreter: a module is imported once per process)."""

import json
import subprocess
import sys

import pytest

from kernels import compiled

FLIGHT = """
import json, sys
from pathlib import Path
from kernels import compiled
if sys.argv[1]:
    compiled.activate(Path(sys.argv[1]))
import autopilot.core.guidance  # the mission's legs: compiled too, not flown here
from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.vehicle import load_vehicle
from campaign.metrics import run_digest
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState
from sitl.events import paper_robustness
vehicle = load_vehicle("auv")
spiral = PaperSpiral()
p = spiral.sample(0.0).pos
start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
events = paper_robustness(5.0, 10.0)
log = run_closed_loop(vehicle, make_controller(vehicle), spiral, 15.0, start, events, seed=4)
print(json.dumps({"digest": run_digest(log), "loaded": compiled.loaded()}))
"""


def _fly(build_dir: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", FLIGHT, build_dir],
        capture_output=True,
        text=True,
        check=True,
        cwd=compiled.ROOT,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_without_a_build_every_module_runs_pure_and_says_so(tmp_path):
    pure = _fly("")
    empty = _fly(str(tmp_path))
    assert set(pure["loaded"].values()) == {"pure"}
    assert set(empty["loaded"].values()) == {"pure"}
    assert set(pure["loaded"]) == set(compiled.MODULES)
    assert empty["digest"] == pure["digest"]


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_the_compiled_modules_fly_the_pure_modules_floats_bit_for_bit():
    if not compiled.loadable(compiled.DEFAULT_DIR):
        pytest.skip("no compiled build (make compiled)")
    native = _fly(str(compiled.DEFAULT_DIR))
    pure = _fly("")
    assert set(native["loaded"].values()) == {"compiled"}
    assert native["digest"] == pure["digest"]
