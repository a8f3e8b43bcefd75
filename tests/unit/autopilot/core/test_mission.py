"""Mission interpretation: frames convert both ways; every bad item gets its MAV_MISSION code."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission import (
    ChangeSpeed,
    ConditionYaw,
    LoiterTurns,
    MissionError,
    MissionLimits,
    Waypoint,
    interpret,
)
from auvlink.geo import GeoOrigin
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.records import RawMissionItem
from auvlink.vehicle import load_vehicle

ORIGIN = GeoOrigin()
LIMITS = MissionLimits(max_depth=300.0, max_speed=1.2, cruise_speed=0.5)
NAN = math.nan
WP = mavlink.MAV_CMD_NAV_WAYPOINT
LOITER = mavlink.MAV_CMD_NAV_LOITER_TURNS
SPEED = mavlink.MAV_CMD_DO_CHANGE_SPEED
YAW = mavlink.MAV_CMD_CONDITION_YAW
LOCAL = mavlink.MAV_FRAME_LOCAL_NED
GLOBAL_FRAMES = (
    mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
)


def raw(
    command: int = WP,
    params: tuple[float, float, float, float] = (0.0, 0.0, 0.0, NAN),
    xyz: tuple[float, float, float] = (0.0, 0.0, 5.0),
    frame: int = LOCAL,
    seq: int = 0,
    is_int: bool = True,
) -> RawMissionItem:
    return RawMissionItem(seq, frame, command, *params, *xyz, is_int=is_int)


def local_int(x: float, y: float, z: float) -> tuple[float, float, float]:
    return (float(round(x * 1e4)), float(round(y * 1e4)), z)


def only(item: RawMissionItem):
    (parsed,) = interpret([item], ORIGIN, LIMITS).items
    return parsed


def test_local_int_items_are_metres_times_1e4():
    wp = only(raw(xyz=local_int(12.3456, -7.5, 20.0)))
    assert wp.position == pytest.approx((12.3456, -7.5, 20.0))


def test_local_float_items_are_metres():
    wp = only(raw(xyz=(12.3456, -7.5, 20.0), is_int=False))
    assert wp.position == pytest.approx((12.3456, -7.5, 20.0))


@given(
    st.floats(-5000.0, 5000.0),
    st.floats(-5000.0, 5000.0),
    st.floats(0.0, 300.0),
    st.sampled_from(GLOBAL_FRAMES),
    st.booleans(),
)
def test_global_items_round_trip_through_the_origin(x, y, depth, frame, is_int):
    """A local point sent as lat/lon (1e7 ints or float degrees) comes back to itself."""
    lat, lon, alt = ORIGIN.to_geodetic(x, y, depth)
    scale = 1e7 if is_int else 1.0
    fields = (round(lat * scale), round(lon * scale)) if is_int else (lat, lon)
    wp = only(raw(xyz=(float(fields[0]), float(fields[1]), alt), frame=frame, is_int=is_int))
    quantum = 0.02 if is_int else 1e-6  # 1e-7 degree is about a centimetre
    assert wp.position[0] == pytest.approx(x, abs=quantum)
    assert wp.position[1] == pytest.approx(y, abs=quantum)
    assert wp.position[2] == pytest.approx(depth, abs=1e-9)


def test_global_altitude_is_negative_below_the_surface():
    lat, lon = ORIGIN.lat, ORIGIN.lon
    item = raw(xyz=(lat * 1e7, lon * 1e7, -42.0), frame=mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
    assert only(item).position == pytest.approx((0.0, 0.0, 42.0), abs=1e-6)


def test_waypoint_fields():
    wp = only(raw(params=(3.0, 0.7, 0.0, 270.0)))
    assert wp == Waypoint(0, (0.0, 0.0, 5.0), 3.0, 0.7, pytest.approx(-math.pi / 2))
    assert math.isnan(only(raw(params=(0.0, 0.5, 0.0, NAN))).yaw)


def test_zero_acceptance_radius_means_the_default():
    """QGC and MAVProxy send 0, which MAVLink autopilots read as "use the default"."""
    assert only(raw(params=(0.0, 0.0, 0.0, NAN))).acceptance_radius == LIMITS.acceptance_radius


def test_loiter_turns_fields_and_direction():
    item = only(raw(LOITER, (2.5, 0.0, -8.0, 0.0), local_int(3.0, 4.0, 50.0)))
    assert item == LoiterTurns(0, pytest.approx((3.0, 4.0)), 2.5, -8.0, 50.0)
    assert not item.clockwise
    assert only(raw(LOITER, (1.0, 0.0, 8.0, 0.0))).clockwise


def test_change_speed_conventions():
    assert only(raw(SPEED, (1.0, 0.8, -1.0, 0.0))) == ChangeSpeed(0, 0.8)
    assert only(raw(SPEED, (1.0, -1.0, -1.0, 0.0))) == ChangeSpeed(0, None)
    assert only(raw(SPEED, (1.0, -2.0, -1.0, 0.0))) == ChangeSpeed(0, LIMITS.cruise_speed)


def test_condition_yaw_is_absolute_and_wrapped():
    assert only(raw(YAW, (200.0, 0.0, 0.0, 0.0))) == ConditionYaw(
        0, pytest.approx(math.radians(-160.0))
    )


@pytest.mark.parametrize("frame", [mavlink.MAV_FRAME_MISSION, mavlink.MAV_FRAME_BODY_NED, 99])
def test_do_items_take_any_frame(frame):
    """DO and CONDITION items carry no position; ground stations put all sorts of frames."""
    assert isinstance(only(raw(SPEED, (1.0, 0.8, -1.0, 0.0), frame=frame)), ChangeSpeed)
    assert isinstance(only(raw(YAW, (10.0, 0.0, 0.0, 0.0), frame=frame)), ConditionYaw)


E = mavlink
BAD_ITEMS = {
    "unsupported command": (raw(mavlink.MAV_CMD_NAV_LAND), E.MAV_MISSION_UNSUPPORTED, "NAV_LAND"),
    "body frame": (raw(frame=mavlink.MAV_FRAME_BODY_NED), E.MAV_MISSION_UNSUPPORTED_FRAME, "frame"),
    "ENU frame": (raw(frame=mavlink.MAV_FRAME_LOCAL_ENU), E.MAV_MISSION_UNSUPPORTED_FRAME, "frame"),
    "terrain frame": (
        raw(frame=mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT),
        E.MAV_MISSION_UNSUPPORTED_FRAME,
        "TERRAIN",
    ),
    "mission frame on a nav item": (
        raw(LOITER, (1.0, 0.0, 5.0, 0.0), frame=mavlink.MAV_FRAME_MISSION),
        E.MAV_MISSION_UNSUPPORTED_FRAME,
        "frame",
    ),
    "hold NaN": (raw(params=(NAN, 0.0, 0.0, NAN)), E.MAV_MISSION_INVALID_PARAM1, "param1"),
    "hold negative": (raw(params=(-1.0, 0.0, 0.0, NAN)), E.MAV_MISSION_INVALID_PARAM1, "hold"),
    "acceptance NaN": (raw(params=(0.0, NAN, 0.0, NAN)), E.MAV_MISSION_INVALID_PARAM2, "param2"),
    "acceptance negative": (
        raw(params=(0.0, -0.5, 0.0, NAN)),
        E.MAV_MISSION_INVALID_PARAM2,
        "acceptance radius",
    ),
    "yaw infinite": (raw(params=(0.0, 0.0, 0.0, math.inf)), E.MAV_MISSION_INVALID_PARAM4, "yaw"),
    "x NaN": (raw(xyz=(NAN, 0.0, 5.0), is_int=False), E.MAV_MISSION_INVALID_PARAM5_X, "x"),
    "y NaN": (raw(xyz=(0.0, NAN, 5.0), is_int=False), E.MAV_MISSION_INVALID_PARAM6_Y, "y"),
    "z NaN": (raw(xyz=(0.0, 0.0, NAN)), E.MAV_MISSION_INVALID_PARAM7, "z"),
    "too deep": (raw(xyz=(0.0, 0.0, 301.0)), E.MAV_MISSION_INVALID_PARAM7, "depth"),
    "above the surface": (raw(xyz=(0.0, 0.0, -1.0)), E.MAV_MISSION_INVALID_PARAM7, "surface"),
    "global above the surface": (
        raw(xyz=(ORIGIN.lat * 1e7, ORIGIN.lon * 1e7, 3.0), frame=mavlink.MAV_FRAME_GLOBAL_INT),
        E.MAV_MISSION_INVALID_PARAM7,
        "altitude",
    ),
    "global too deep": (
        raw(xyz=(ORIGIN.lat, ORIGIN.lon, -400.0), frame=mavlink.MAV_FRAME_GLOBAL, is_int=False),
        E.MAV_MISSION_INVALID_PARAM7,
        "depth",
    ),
    "latitude beyond 90": (
        raw(xyz=(91e7, 0.0, -1.0), frame=mavlink.MAV_FRAME_GLOBAL_INT),
        E.MAV_MISSION_INVALID_PARAM5_X,
        "latitude",
    ),
    "longitude beyond 180": (
        raw(xyz=(ORIGIN.lat, 181.0, -1.0), frame=mavlink.MAV_FRAME_GLOBAL, is_int=False),
        E.MAV_MISSION_INVALID_PARAM6_Y,
        "longitude",
    ),
    "north beyond range": (
        raw(xyz=local_int(60_000.0, 0.0, 5.0)),
        E.MAV_MISSION_INVALID_PARAM5_X,
        "range",
    ),
    "east beyond range": (
        raw(
            xyz=(ORIGIN.lat * 1e7, (ORIGIN.lon + 1.0) * 1e7, -1.0),
            frame=mavlink.MAV_FRAME_GLOBAL_INT,
        ),
        E.MAV_MISSION_INVALID_PARAM6_Y,
        "range",
    ),
    "zero turns": (raw(LOITER, (0.0, 0.0, 5.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "turns"),
    "negative turns": (raw(LOITER, (-1.0, 0.0, 5.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "turns"),
    "NaN turns": (raw(LOITER, (NAN, 0.0, 5.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "turns"),
    "zero radius": (raw(LOITER, (1.0, 0.0, 0.0, 0.0)), E.MAV_MISSION_INVALID_PARAM3, "radius"),
    "NaN radius": (raw(LOITER, (1.0, 0.0, NAN, 0.0)), E.MAV_MISSION_INVALID_PARAM3, "radius"),
    "helix too deep": (
        raw(LOITER, (1.0, 0.0, 5.0, 0.0), (0.0, 0.0, 500.0)),
        E.MAV_MISSION_INVALID_PARAM7,
        "depth",
    ),
    "speed NaN": (raw(SPEED, (1.0, NAN, -1.0, 0.0)), E.MAV_MISSION_INVALID_PARAM2, "speed"),
    "speed zero": (raw(SPEED, (1.0, 0.0, -1.0, 0.0)), E.MAV_MISSION_INVALID_PARAM2, "speed"),
    "speed negative": (raw(SPEED, (1.0, -3.0, -1.0, 0.0)), E.MAV_MISSION_INVALID_PARAM2, "speed"),
    "speed beyond max": (
        raw(SPEED, (1.0, 1.5, -1.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM2,
        "exceeds",
    ),
    "yaw heading NaN": (raw(YAW, (NAN, 0.0, 0.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "heading"),
    "relative yaw": (raw(YAW, (10.0, 0.0, 1.0, 1.0)), E.MAV_MISSION_INVALID_PARAM4, "absolute"),
}


@pytest.mark.parametrize("bad, code, words", BAD_ITEMS.values(), ids=BAD_ITEMS.keys())
def test_every_invalid_item_yields_its_code_and_seq(bad: RawMissionItem, code: int, words: str):
    good = [raw(seq=0), raw(SPEED, (1.0, 0.8, -1.0, 0.0), seq=1)]
    with pytest.raises(MissionError) as caught:
        interpret([*good, replace(bad, seq=2)], ORIGIN, LIMITS)
    err = caught.value
    assert (err.code, err.seq) == (code, 2), err.message
    assert err.message.startswith("item 2 (")
    assert words.lower() in err.message.lower()
    assert err.code_name.startswith("MAV_MISSION_")


def test_out_of_order_seq_is_an_invalid_sequence():
    with pytest.raises(MissionError) as caught:
        interpret([raw(seq=0), raw(seq=2)], ORIGIN, LIMITS)
    assert caught.value.code == mavlink.MAV_MISSION_INVALID_SEQUENCE
    assert caught.value.seq == 2


def test_empty_mission_is_valid():
    assert len(interpret([], ORIGIN, LIMITS)) == 0


def test_limits_come_from_the_vehicle_and_are_checked():
    vehicle = load_vehicle("auv")
    assert MissionLimits.for_vehicle(vehicle).max_depth == vehicle.max_depth
    assert MissionLimits.for_vehicle(vehicle, max_speed=2.0).max_speed == 2.0
    with pytest.raises(ValueError, match="cruise_speed"):
        MissionLimits(max_speed=0.4, cruise_speed=0.5)
    with pytest.raises(ValueError, match="acceleration"):
        MissionLimits(acceleration=0.0)


def test_paper_spiral_mission_reproduces_eq36():
    """Heading pi/3, a start at eq. 36's t = 0 point, then 0.1 m/s around and 1 m/s down."""
    limits = MissionLimits.for_vehicle(load_vehicle("auv"))
    items = interpret(paper_spiral_mission(), ORIGIN, limits).items
    yaw, start, speed, helix = items
    assert yaw == ConditionYaw(0, pytest.approx(math.pi / 3))
    assert start.position == pytest.approx((0.0, 10.0, 0.0))
    assert math.isnan(start.yaw)
    assert speed.speed == pytest.approx(math.hypot(10 * 0.01, 1.0))
    assert helix.centre == (0.0, 0.0)
    assert helix.radius == -10.0  # eq. 36's bearing decreases: counter-clockwise from above
    assert helix.end_depth == 1000.0
    assert helix.turns * 2 * math.pi == pytest.approx(1000.0 * 0.01)
