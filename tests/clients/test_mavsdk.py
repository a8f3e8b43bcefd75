"""MAVSDK (MissionRaw and Action, as users' scripts: tests/clients/mavsdk_*.py) against the
real `sitl` and `autopilot`, with each identity."""

import math
import re
import subprocess
import sys
from pathlib import Path

from pymavlink import mavutil

from auvlink.geo import GeoOrigin

M = mavutil.mavlink


def mavsdk_script(name: str, stack) -> subprocess.CompletedProcess:
    """A MAVSDK script of this folder in its own process (MAVSDK is a native library: its
    teardown belongs to a process of its own). MAVSDK is a dev dependency: a missing one
    fails here, it does not skip."""
    return subprocess.run(
        [sys.executable, str(Path(__file__).parent / name), str(stack.gcs_port)],
        capture_output=True,
        text=True,
        timeout=240,
        stdin=subprocess.DEVNULL,
    )


def test_mavsdk_uploads_arms_starts_and_finishes_a_mission(generic_stack):
    """MAVSDK's start_mission() needs the generic identity: with an ArduPilot submarine its
    mode calls fail before sending anything, as with a real ArduSub."""
    run = mavsdk_script("mavsdk_mission.py", generic_stack)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    progress = re.findall(r"^progress (\d+)/(\d+)$", run.stdout, re.MULTILINE)
    assert progress == [("2", "2")]


def test_mavsdk_uploads_a_mission_with_home_to_the_default_identity(stack):
    """MissionRaw with home in item 0 goes up as it is; a download of item 0 gives the
    vehicle's own home; arming works, and start_mission() fails in MAVSDK itself, as with a
    real ArduSub (it cannot translate AUTO for MAV_TYPE_SUBMARINE)."""
    run = mavsdk_script("mavsdk_ardupilot_mission.py", stack)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    origin = GeoOrigin()
    assert "downloaded 3" in run.stdout
    assert f"item 0 {origin.lat:.7f} {origin.lon:.7f} 0" in run.stdout
    assert "armed" in run.stdout
    assert "start_mission: refused" in run.stdout
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.autopilot == M.MAV_AUTOPILOT_ARDUPILOTMEGA and hb.custom_mode != 3


def test_mavsdk_holds_and_goes_to_a_location_with_the_generic_identity(generic_stack):
    """hold() enters POSHOLD (PX4's AUTO/LOITER), goto_location() sends DO_REPOSITION, which
    takes the vehicle to GUIDED and there."""
    run = mavsdk_script("mavsdk_hold_and_goto.py", generic_stack)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "hold ok" in run.stdout
    north, east, down = (float(v) for v in run.stdout.split("at ")[1].split())
    assert math.dist((north, east, down), (6.0, 6.0, 3.0)) < 0.5
