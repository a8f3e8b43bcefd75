"""REQUEST_DATA_STREAM as ArduPilot honours it, through the ground-station service's real
route: each group sets its messages' rates (counted per second of simulation time), 0 stops,
ALL sets every group, bad requests change nothing."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.data_streams import GROUPS
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.telemetry import BUILDERS
from auvlink.vehicle import load_vehicle


@pytest.fixture
def service():
    return GroundStationService(Onboard.build(load_vehicle("auv")))


def request(service, stream: int, rate: int, start_stop: int = 1, target: int = 1):
    gcs, vehicle = mavlink.MAVLink(None, 255, 190), mavlink.MAVLink(None, 1, 1)
    msg = mavlink.MAVLink_request_data_stream_message(target, 1, stream, rate, start_stop)
    return service.handle(vehicle.parse_buffer(msg.pack(gcs))[0], 0.0)


def per_second(service, name: str, seconds: float = 20.0) -> float:
    """How many ``name`` the streams send per second of simulation time, run at 1x."""
    streams = service.onboard.streams
    start = getattr(service, "_test_clock", 0.0)
    n, step = 0, 0.01
    for k in range(round(seconds / step)):
        t = start + k * step
        n += name in streams.due(t, t)
    service._test_clock = start + seconds
    return n / seconds


def test_a_group_sets_the_rate_of_its_messages_only(service):
    per_second(service, "VFR_HUD", 1.0)  # past the first instant, when every stream is due
    assert per_second(service, "VFR_HUD") == pytest.approx(4.0, abs=0.1)
    assert request(service, mavlink.MAV_DATA_STREAM_EXTRA2, 1) == []
    assert per_second(service, "VFR_HUD") == pytest.approx(1.0, abs=0.1)
    assert service.onboard.streams.interval_us("ATTITUDE") == 100_000  # EXTRA1: untouched


def test_stop_and_zero_rate_stop_the_group(service):
    request(service, mavlink.MAV_DATA_STREAM_POSITION, 5, start_stop=0)
    streams = service.onboard.streams
    assert streams.interval_us("LOCAL_POSITION_NED") == streams.interval_us("GLOBAL_POSITION_INT")
    assert streams.interval_us("LOCAL_POSITION_NED") == -1
    assert per_second(service, "LOCAL_POSITION_NED") == 0.0
    request(service, mavlink.MAV_DATA_STREAM_POSITION, 3)
    assert per_second(service, "LOCAL_POSITION_NED") == pytest.approx(3.0, abs=0.1)
    request(service, mavlink.MAV_DATA_STREAM_RAW_SENSORS, 0)
    assert streams.interval_us("SCALED_PRESSURE2") == -1


def test_all_sets_every_group_and_leaves_the_heartbeat(service):
    request(service, mavlink.MAV_DATA_STREAM_ALL, 2)
    streams = service.onboard.streams
    for name in (n for group in GROUPS.values() for n in group):
        assert streams.interval_us(name) == 500_000, name
    assert streams.interval_us("HEARTBEAT") == 1_000_000
    assert streams.interval_us("POSITION_TARGET_LOCAL_NED") == 100_000


def test_the_groups_are_ardusubs_for_the_messages_this_vehicle_sends():
    names = [n for group in GROUPS.values() for n in group]
    assert len(names) == len(set(names)) and set(names) <= set(BUILDERS)
    assert GROUPS[mavlink.MAV_DATA_STREAM_EXTRA2] == ("VFR_HUD",)
    assert "SERVO_OUTPUT_RAW" in GROUPS[mavlink.MAV_DATA_STREAM_RC_CHANNELS]
    assert "BATTERY_STATUS" in GROUPS[mavlink.MAV_DATA_STREAM_EXTRA3]


@pytest.mark.parametrize(
    ("stream", "rate", "start_stop", "target"),
    [(mavlink.MAV_DATA_STREAM_ALL, 60_000, 1, 1),  # refused with a text
     (mavlink.MAV_DATA_STREAM_ALL, 51, 1, 1),
     (mavlink.MAV_DATA_STREAM_ALL, 1, 2, 1),  # neither start nor stop: ignored
     (77, 1, 1, 1),  # no such group
     (mavlink.MAV_DATA_STREAM_RAW_CONTROLLER, 1, 1, 1),  # a group ArduSub has nothing in
     (mavlink.MAV_DATA_STREAM_ALL, 1, 1, 42)],  # another vehicle's
)  # fmt: skip
def test_bad_or_foreign_requests_change_no_rate(service, stream, rate, start_stop, target):
    streams = service.onboard.streams
    before = {name: streams.interval_us(name) for name in BUILDERS}
    answers = request(service, stream, rate, start_stop, target)
    assert {name: streams.interval_us(name) for name in BUILDERS} == before
    refused = [m.text for m in answers if m.get_type() == "STATUSTEXT"]
    assert bool(refused) == (rate > 50), refused


def test_a_rate_that_is_not_a_rate_is_refused_by_the_scheduler(service):
    streams = service.onboard.streams
    for bad in (float("nan"), -1.0, float("inf")):
        with pytest.raises(ValueError, match="not a rate"):
            streams.set_rate("VFR_HUD", bad)
    assert streams.interval_us("VFR_HUD") == 250_000
