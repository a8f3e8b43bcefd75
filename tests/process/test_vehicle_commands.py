"""`groundstation upload|download|param|status` as processes against the vehicle end of
tests/support/vehicle_end.py (real UDP, the real mission and parameter services): what a
script sees, output and exit status, and an interrupted command saying so."""

from __future__ import annotations

import signal

import pytest

from auvlink.records import RawMissionItem
from groundstation.missionfile import format_wpl
from tests.support.missions import same_items, waypoints
from tests.support.processes import run, start, wait_until_it_catches
from tests.support.text import number
from tests.support.vehicle_end import VehicleHarness, free_udp_port, refuse_deep


@pytest.fixture
def port():
    return free_udp_port()


def groundstation(port: int, *args):
    return run("groundstation", "--connect", f"udpin:127.0.0.1:{port}", *args, timeout=60)


def test_upload_download_and_a_refusal(port, tmp_path):
    mission = tmp_path / "m.waypoints"
    mission.write_text(format_wpl(waypoints(6)))
    back = tmp_path / "back.plan"
    with VehicleHarness(port, validate=refuse_deep) as vehicle:
        done = groundstation(port, "upload", mission)
        assert done.returncode == 0, done.stderr
        assert number(done.stdout, "uploaded") == 6
        assert same_items(vehicle.mission.items, waypoints(6))
        done = groundstation(port, "download", back)
        assert done.returncode == 0, done.stderr
        deep = waypoints(2)
        deep[1] = RawMissionItem(1, 1, 16, 0, 1, 0, 0, 0, 0, 300.0)
        mission.write_text(format_wpl(deep))
        refused = groundstation(port, "upload", mission)
        assert len(vehicle.mission.items) == 6
    assert '"fileType": "Plan"' in back.read_text()
    assert refused.returncode == 2
    line = refused.stderr.strip()
    assert line.startswith("groundstation: error: vehicle refused the mission")
    assert "MAV_MISSION_INVALID_PARAM7" in line and number(line, "item") == 1
    assert "\n" not in line


def test_param_set_and_its_refusal(port):
    with VehicleHarness(port) as vehicle:
        done = groundstation(port, "param", "set", "ADRC_Z_WC", "1.5")
        assert done.returncode == 0, done.stderr
        assert number(done.stdout, "ADRC_Z_WC") == 1.5
        assert vehicle.params.get("ADRC_Z_WC") == 1.5
        refused = groundstation(port, "param", "set", "ADRC_Z_WC", "inf")
        assert vehicle.params.get("ADRC_Z_WC") == 1.5
    assert refused.returncode == 2
    assert "refused ADRC_Z_WC = inf and kept" in refused.stderr
    assert number(refused.stderr, "kept") == 1.5


def test_errors_without_a_vehicle(port, tmp_path):
    bad = tmp_path / "notes.txt"
    bad.write_text("shopping list\n")
    done = groundstation(port, "upload", bad)
    assert done.returncode == 2
    assert done.stderr == (
        f"groundstation: error: {bad}:1: not a mission file: expected 'QGC WPL 110', "
        "found 'shopping list'\n"
    )
    done = groundstation(port, "status", "--wait", "0.3")
    assert done.returncode == 2
    assert f"no vehicle heard on udpin:127.0.0.1:{port} within 0.3 s" in done.stderr


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_command_says_so_and_exits_128_plus_the_signal(port, sig, status):
    """A job with an end of its own (here waiting for a vehicle that never comes) that is
    stopped must not look finished to a script; the processes that run until stopped exit 0
    (tests/process/test_signals.py)."""
    proc = start("groundstation", "--connect", f"udpin:127.0.0.1:{port}", "status", "--wait", 60)
    wait_until_it_catches(proc.pid, signal.SIGTERM)  # Python catches SIGINT from the start
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == status
    assert err.strip().splitlines()[-1] == f"groundstation: interrupted by {sig.name}"
