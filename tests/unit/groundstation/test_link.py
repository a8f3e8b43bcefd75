"""The ground-station client against the vehicle services over real UDP on 127.0.0.1.

The vehicle end is tests/mav_harness.py: a thread with its own socket and a bare pymavlink
object driving the real MissionService and ParamService; it can drop datagrams (seeded).
The last tests run the ``groundstation`` console script as a real process.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission import MissionError
from auvlink.cli import UserError
from auvlink.mavlink.mission_items import home_item
from auvlink.records import RawMissionItem
from groundstation.link import Timing, VehicleLink
from groundstation.missionfile import MissionFile, format_wpl
from tests.mav_harness import HOME, VehicleHarness, free_udp_port

GROUNDSTATION = Path(sys.executable).with_name("groundstation")


def waypoints(n: int, frame: int = mavlink.MAV_FRAME_LOCAL_NED) -> list[RawMissionItem]:
    return [
        RawMissionItem(i, frame, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 0, math.nan, i * 50000, -i, 3)
        for i in range(n)
    ]


def same_items(a, b) -> bool:
    def key(it):
        return tuple(
            "nan" if isinstance(v, float) and math.isnan(v) else v for v in vars(it).values()
        )

    return [key(x) for x in a] == [key(x) for x in b]


def as_downloaded(items: list[RawMissionItem]) -> list[RawMissionItem]:
    """What an ArduPilot vehicle gives back: its own home in item 0, the rest as sent."""
    return [home_item(*HOME), *items[1:]]


def refuse_deep(items):
    """A validator like the autopilot's: items deeper than 100 m cannot be flown."""
    for it in items:
        if it.z > 100:
            raise MissionError(mavlink.MAV_MISSION_INVALID_PARAM7, it.seq, "deeper than 100 m")


def eventually(condition, within: float = 1.0) -> bool:
    """Whether ``condition()`` becomes true soon: the vehicle thread reads its socket later."""
    deadline = time.monotonic() + within
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


@pytest.fixture
def port():
    return free_udp_port()


def link_to(port: int, **kwargs) -> VehicleLink:
    return VehicleLink(f"udpin:127.0.0.1:{port}", wait=3, **kwargs)


def test_upload_then_download_round_trips(port):
    items = waypoints(12)
    with VehicleHarness(port) as vehicle, link_to(port) as link:
        link.upload_mission(items)
        assert same_items(vehicle.mission.items, items)
        assert same_items(link.download_mission(), as_downloaded(items))
        assert vehicle.received.count("MISSION_ITEM_INT") == 12
        assert eventually(lambda: "MISSION_ACK" in vehicle.received)  # the download was closed
        link.clear_mission()
        assert vehicle.mission.items == ()
        assert link.download_mission() == []


def test_a_refused_item_is_reported_and_the_old_mission_kept(port):
    good = waypoints(3)
    bad = waypoints(5)
    bad[3] = RawMissionItem(3, mavlink.MAV_FRAME_LOCAL_NED, 16, 0, 1, 0, 0, 0, 0, 500.0)
    with VehicleHarness(port, validate=refuse_deep) as vehicle, link_to(port) as link:
        link.upload_mission(good)
        with pytest.raises(UserError) as err:
            link.upload_mission(bad)
        assert same_items(vehicle.mission.items, good)
    message = str(err.value)
    assert "MAV_MISSION_INVALID_PARAM7" in message
    assert "item 3" in message and "deeper than 100 m" in message


def test_upload_and_download_survive_20_percent_loss(port):
    items = waypoints(15, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
    with VehicleHarness(port, loss=0.2, seed=3) as vehicle, link_to(port) as link:
        link.upload_mission(items)
        assert same_items(vehicle.mission.items, items)
        assert same_items(link.download_mission(), as_downloaded(items))
        assert vehicle.dropped > 0
        assert vehicle.received.count("MISSION_ITEM_INT") >= 15


def test_commands_resend_with_confirmation_incremented(port):
    drops = {"COMMAND_LONG": 2}
    with VehicleHarness(port, drop_incoming=drops) as vehicle, link_to(port) as link:
        link.arm()
        assert vehicle.armed
        assert vehicle.commands == [(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 2)]
        link.set_mode("poshold")
        assert vehicle.custom_mode == 16
        with pytest.raises(UserError, match="unknown mode 'FLY'"):
            link.set_mode("FLY")
        link.disarm()
        with pytest.raises(UserError, match="MAV_CMD_MISSION_START with MAV_RESULT_DENIED"):
            link.start_mission()


@pytest.mark.parametrize(
    ("autopilot", "flown"),
    [
        (mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, [1, 2, 3]),
        (mavlink.MAV_AUTOPILOT_GENERIC, [0, 1, 2, 3]),
    ],
)
def test_a_flown_mission_is_followed_to_its_end(port, autopilot, flown):
    """Progress in the vehicle's seqs: an ArduPilot vehicle does not fly item 0 (home)."""
    items = waypoints(4)
    with VehicleHarness(port, autopilot=autopilot) as vehicle, link_to(port) as link:
        link.upload_mission(items)
        link.arm()
        link.start_mission()
        events = list(link.follow_mission(len(items), idle_timeout=2))
        assert vehicle.custom_mode == 3
        status = link.status(wait=0.3)
    reached = [e.seq for e in events if e.kind == "reached"]
    assert reached == flown
    assert status.mode == "AUTO" and status.armed and status.mission_total == 4


def plan_file(planned_home=None) -> MissionFile:
    """Two waypoints and a jump back to the first (doJumpIds 5, 6, 7), as a .plan gives them."""
    items = waypoints(2) + [RawMissionItem(2, 2, mavlink.MAV_CMD_DO_JUMP, 5, 1, 0, 0, 0, 0, 0)]
    return MissionFile(tuple(items), planned_home, (5, 6, 7))


def test_a_plan_goes_to_an_ardupilot_vehicle_after_home_and_to_a_generic_one_as_it_is(port):
    with VehicleHarness(port) as vehicle, link_to(port) as link:
        assert link.home_first
        sent = link.upload_file(plan_file((47.5, 8.5, 400.0)))
        stored = vehicle.mission.items
        assert same_items(stored, sent) and len(stored) == 4
        assert (stored[0].x, stored[0].y, stored[0].z) == (475000000, 85000000, 400.0)
        assert [i.seq for i in stored] == [0, 1, 2, 3]
        assert stored[3].param1 == 1  # doJumpId 5 is the first waypoint: seq 1 after home
        link.upload_file(plan_file())  # no planned home: the vehicle's own
        assert vehicle.mission.items[0].x == round(HOME[0] * 1e7)
        assert (mavlink.MAV_CMD_REQUEST_MESSAGE, 0) in vehicle.commands
    generic = free_udp_port()
    with (
        VehicleHarness(generic, autopilot=mavlink.MAV_AUTOPILOT_GENERIC) as vehicle,
        link_to(generic) as link,
    ):
        assert not link.home_first
        link.upload_file(plan_file((47.5, 8.5, 400.0)))
        stored = vehicle.mission.items
        assert len(stored) == 3 and stored[0].x == 0 and stored[2].param1 == 0


def test_a_wpl_file_is_sent_as_it_is_whatever_the_vehicle(port):
    rows = MissionFile(tuple(waypoints(3)))
    with VehicleHarness(port) as vehicle, link_to(port) as link:
        link.upload_file(rows)
        assert same_items(vehicle.mission.items, waypoints(3))


def test_parameters_over_the_link(port, tmp_path):
    path = tmp_path / "params.json"
    with VehicleHarness(port, param_path=path, loss=0.1, seed=5) as vehicle, link_to(port) as link:
        listed = link.param_list()
        assert [p.name for p in listed] == [s.name for s in vehicle.params.specs]
        assert link.param_set("ADRC_X_W0", 12.5).value == 12.5
        with pytest.raises(UserError, match=r"refused ADRC_X_W0 = nan and kept 12\.5"):
            link.param_set("ADRC_X_W0", math.nan)
        with pytest.raises(UserError, match=r"refused ADRC_X_W0 = 100000 and kept 12\.5"):
            link.param_set("ADRC_X_W0", 1e5)
        assert link.param_get("FS_GCS_ENABLE").value == 1
        with pytest.raises(UserError, match="no parameter NOPE"):
            link.param_get("NOPE")
    assert vehicle.params.get("ADRC_X_W0") == 12.5
    assert '"ADRC_X_W0": 12.5' in path.read_text()


def test_no_vehicle_is_a_clear_error(port):
    started = time.monotonic()
    with pytest.raises(
        UserError, match=rf"no vehicle heard on udpin:127.0.0.1:{port} within 0.3 s"
    ):
        VehicleLink(f"udpin:127.0.0.1:{port}", wait=0.3)
    assert time.monotonic() - started < 1.5


def test_a_silent_vehicle_fails_the_request_not_the_process(port):
    fast = Timing(answer_timeout=0.1, attempts=2)
    with (
        VehicleHarness(port, drop_incoming={"PARAM_REQUEST_READ": 99}),
        link_to(port, timing=fast) as link,
        pytest.raises(UserError, match="parameter ADRC_X_WC: no answer .* after 2 tries"),
    ):
        link.param_get("ADRC_X_WC")


# --- the console script as a real process --------------------------------------------------


def groundstation(port: int, *args: str) -> subprocess.CompletedProcess:
    cmd = [str(GROUNDSTATION), "--connect", f"udpin:127.0.0.1:{port}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=30)


def test_cli_upload_download_and_refusal(port, tmp_path):
    mission = tmp_path / "m.waypoints"
    mission.write_text(format_wpl(waypoints(6)))
    back = tmp_path / "back.plan"
    with VehicleHarness(port, validate=refuse_deep) as vehicle:
        done = groundstation(port, "upload", str(mission))
        assert done.returncode == 0, done.stderr
        assert "uploaded 6 mission items" in done.stdout
        assert same_items(vehicle.mission.items, waypoints(6))
        done = groundstation(port, "download", str(back))
        assert done.returncode == 0, done.stderr
        deep = waypoints(2)
        deep[1] = RawMissionItem(1, 1, 16, 0, 1, 0, 0, 0, 0, 300.0)
        mission.write_text(format_wpl(deep))
        refused = groundstation(port, "upload", str(mission))
        assert len(vehicle.mission.items) == 6
    assert '"fileType": "Plan"' in back.read_text()
    assert refused.returncode == 2
    line = refused.stderr.strip()
    assert line.startswith("groundstation: error: vehicle refused the mission")
    assert "MAV_MISSION_INVALID_PARAM7" in line and "item 1" in line and "\n" not in line


def test_cli_param_set_and_its_refusal(port):
    with VehicleHarness(port) as vehicle:
        done = groundstation(port, "param", "set", "ADRC_Z_WC", "1.5")
        assert done.returncode == 0, done.stderr
        assert "ADRC_Z_WC" in done.stdout and "1.5" in done.stdout
        assert vehicle.params.get("ADRC_Z_WC") == 1.5
        refused = groundstation(port, "param", "set", "ADRC_Z_WC", "inf")
        assert vehicle.params.get("ADRC_Z_WC") == 1.5
    assert refused.returncode == 2
    assert "refused ADRC_Z_WC = inf and kept 1.5" in refused.stderr


def test_cli_errors_without_a_vehicle(port, tmp_path):
    bad = tmp_path / "notes.txt"
    bad.write_text("shopping list\n")
    done = groundstation(port, "upload", str(bad))
    assert done.returncode == 2
    assert done.stderr == (
        f"groundstation: error: {bad}:1: not a mission file: expected 'QGC WPL 110', "
        "found 'shopping list'\n"
    )
    done = groundstation(port, "status", "--wait", "0.3")
    assert done.returncode == 2
    assert f"no vehicle heard on udpin:127.0.0.1:{port} within 0.3 s" in done.stderr


def test_streaming_telemetry_does_not_hold_off_a_timeout(port):
    fast = Timing(answer_timeout=0.1, attempts=3)
    drops = {"COMMAND_LONG": 99}
    with (
        VehicleHarness(port, heartbeat_hz=500, drop_incoming=drops) as vehicle,
        link_to(port, timing=fast) as link,
    ):
        started = time.monotonic()
        with pytest.raises(UserError, match="MAV_CMD_COMPONENT_ARM_DISARM: no answer"):
            link.arm()
        assert time.monotonic() - started < 1.0
        assert vehicle.sent > 100


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_command_says_so_and_exits_128_plus_the_signal(sig, status):
    """A job with an end of its own (here waiting for a vehicle that never comes) that is
    stopped must not look finished to a script; the recorder, which runs until stopped, is
    checked to exit 0 in test_recorder."""
    port = free_udp_port()
    gs = Path(sys.executable).with_name("groundstation")
    proc = subprocess.Popen(
        [gs, "--connect", f"udpin:127.0.0.1:{port}", "status"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 20
    while not _catches(proc.pid, signal.SIGTERM) and time.monotonic() < deadline:
        time.sleep(0.05)  # its own handlers are in (Python catches SIGINT from the start)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == status
    assert err.strip().splitlines()[-1] == f"groundstation: interrupted by {sig.name}"


def _catches(pid: int, sig: signal.Signals) -> bool:
    """True once process ``pid`` has a handler for ``sig`` (its SigCgt mask in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False
