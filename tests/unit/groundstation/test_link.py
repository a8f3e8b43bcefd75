"""The ground-station client against the vehicle services over real UDP on 127.0.0.1.

The vehicle end is tests/support/vehicle_end.py: a thread with its own socket and a bare
pymavlink object driving the real MissionService and ParamService; it can drop datagrams
(seeded). The console script on the same vehicle end is tested in
tests/process/test_vehicle_commands.py.
"""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.mission_items import home_item
from auvlink.mavlink.modes import Mode
from auvlink.records import RawMissionItem
from groundstation.link import Timing, VehicleLink
from groundstation.missionfile import MissionFile
from tests.support.bus import wait_for
from tests.support.missions import same_items, waypoints
from tests.support.text import number
from tests.support.vehicle_end import HOME, VehicleHarness, free_udp_port, refuse_deep


def as_downloaded(items: list[RawMissionItem]) -> list[RawMissionItem]:
    """What an ArduPilot vehicle gives back: its own home in item 0, the rest as sent."""
    return [home_item(*HOME), *items[1:]]


def eventually(condition) -> bool:
    """Whether ``condition()`` becomes true (the vehicle thread reads its socket later); 10 s
    is only a hang guard."""
    return wait_for(condition, 10.0, period=0.005)


@pytest.fixture
def port():
    return free_udp_port()


def link_to(port: int, **kwargs) -> VehicleLink:
    return VehicleLink(f"udpin:127.0.0.1:{port}", wait=3, **kwargs)


BRISK = Timing(answer_timeout=0.3, item_timeout=0.2, upload_silence=0.6, param_list_idle=0.4)
"""Faster than the default timing (the upload's silence still longer than the vehicle's
item timeout), so that a lossy link's many resends take less waiting; not so fast that a
vehicle thread slowed by a loaded machine misses every window of a try."""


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
    assert number(message, "item") == 3 and "deeper than 100 m" in message


def test_upload_and_download_survive_20_percent_loss(port):
    items = waypoints(15, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
    with VehicleHarness(port, loss=0.2, seed=3) as vehicle, link_to(port, timing=BRISK) as link:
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
        assert vehicle.custom_mode == Mode.POSHOLD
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
        assert vehicle.custom_mode == Mode.AUTO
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
    lossy = VehicleHarness(port, param_path=path, loss=0.1, seed=5)
    with lossy as vehicle, link_to(port, timing=BRISK) as link:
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
    with pytest.raises(
        UserError, match=rf"no vehicle heard on udpin:127.0.0.1:{port} within 0.3 s"
    ):
        VehicleLink(f"udpin:127.0.0.1:{port}", wait=0.3)


def test_a_silent_vehicle_fails_the_request_not_the_process(port):
    fast = Timing(answer_timeout=0.1, attempts=2)
    with (
        VehicleHarness(port, drop_incoming={"PARAM_REQUEST_READ": 99}),
        link_to(port, timing=fast) as link,
        pytest.raises(UserError, match="parameter ADRC_X_WC: no answer .* after 2 tries"),
    ):
        link.param_get("ADRC_X_WC")
