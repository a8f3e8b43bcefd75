"""The compiled modules are chosen only when built of these sources, say which form runs, and
fly the pure modules' floats (each case in a fresh interpreter: a module is imported once per
process)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from kernels import compiled

FLIGHT = """
import dataclasses, hashlib, json, sys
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
from sitl.events import CompassBias, DvlLockLoss, UsblOutliers, paper_robustness
nav = sys.argv[2]
vehicle = load_vehicle("auv")
vehicle = dataclasses.replace(
    vehicle, sensors=dataclasses.replace(vehicle.sensors, seafloor_depth=40.0)
)
spiral = PaperSpiral()
p = spiral.sample(0.0).pos
start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
if nav == "ideal":
    events = paper_robustness(5.0, 10.0)
else:  # the sensors' faults: outliers gated, a compass bias, the DVL's lock lost a while
    events = [UsblOutliers(3.0, 0.5, None, 6.0), CompassBias(5.0, 0.0, 20.0, 0.0, 4.0),
              DvlLockLoss(8.0, 2.0)]
log = run_closed_loop(
    vehicle, make_controller(vehicle), spiral, 15.0, start, events, seed=4, nav=nav
)
# The navigation's own records, every float by its repr (exact): the verdicts and estimates.
navigation = hashlib.sha256(repr(
    ([dataclasses.astuple(i) for i in log.innovations],
     [dataclasses.astuple(e) for e in log.nav_estimates])
).encode()).hexdigest()[:16]
print(json.dumps({"digest": run_digest(log), "navigation": navigation,
                  "estimates": len(log.nav_estimates), "loaded": compiled.loaded()}))
"""


def _fly(build_dir: str, nav: str = "ideal") -> dict:
    done = subprocess.run(
        [sys.executable, "-c", FLIGHT, build_dir, nav],
        capture_output=True, text=True, check=True, cwd=compiled.ROOT, timeout=300,
    )  # fmt: skip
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


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_the_compiled_navigation_flies_the_pure_sensors_and_estimates_bit_for_bit():
    if not compiled.loadable(compiled.DEFAULT_DIR):
        pytest.skip("no compiled build (make compiled)")
    native = _fly(str(compiled.DEFAULT_DIR), "sensors")
    pure = _fly("", "sensors")
    assert set(native["loaded"].values()) == {"compiled"}
    assert pure["estimates"] > 100  # the estimator started and ran: a flight on its fixes
    assert (native["digest"], native["navigation"]) == (pure["digest"], pure["navigation"])


CHOICE = """
import json, sys
if sys.argv[1:] == ["core-first"]:
    import sitl.dynamics
from kernels import chosen, compiled
import sitl.closed_loop
print(json.dumps({"runs": chosen.RUNS, "loaded": compiled.loaded()}))
"""


def _choose(cwd: Path, env_value: str | None, *args: str) -> dict:
    """An entry point's choice, made in a fresh interpreter started in ``cwd``."""
    env = {k: v for k, v in os.environ.items() if k != compiled.ENV_VAR}
    if env_value is not None:
        env[compiled.ENV_VAR] = env_value
    done = subprocess.run(
        [sys.executable, "-c", CHOICE, *args],
        capture_output=True, text=True, check=True, cwd=cwd, env=env, timeout=120,
    )  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_the_choice_says_pure_and_why_without_a_build_or_when_asked(tmp_path):
    asked = _choose(tmp_path, "0")
    assert asked["runs"] == "pure (AUV_COMPILED=0)"
    assert set(asked["loaded"].values()) == {"pure"}
    empty = _choose(tmp_path, str(tmp_path))
    assert (
        empty["runs"] == f"pure (no build for this Python in {tmp_path.resolve()} (make compiled))"
    )
    assert set(empty["loaded"].values()) == {"pure"}


def test_a_core_imported_before_the_choice_keeps_every_module_pure(tmp_path):
    late = _choose(tmp_path, "1", "core-first")
    assert late["runs"].startswith("pure (") and "imported before the choice" in late["runs"]
    assert set(late["loaded"].values()) == {"pure"}


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_an_entry_point_started_anywhere_takes_the_build_by_default(tmp_path):
    if compiled.build_problem() is not None:
        pytest.skip(f"no usable build: {compiled.build_problem()}")
    chosen = _choose(tmp_path, None)  # outside the repository: the installed packages
    assert chosen["runs"] == "compiled"
    assert set(chosen["loaded"].values()) == {"compiled"}


@pytest.mark.optional(reason="the compiled modules exist only after `make compiled`")
def test_a_build_of_other_sources_is_refused(tmp_path):
    if compiled.build_problem() is not None:
        pytest.skip(f"no usable build: {compiled.build_problem()}")
    stale = tmp_path / "stale"
    shutil.copytree(compiled.DEFAULT_DIR, stale, ignore=shutil.ignore_patterns("c", "tmp"))
    (stale / compiled.DIGEST_FILE).write_text("0" * 64 + "\n")
    refused = _choose(tmp_path, str(stale))
    assert refused["runs"] == f"pure (the build in {stale} is not of these sources (make compiled))"
    assert set(refused["loaded"].values()) == {"pure"}
