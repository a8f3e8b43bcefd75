"""Mission interpretation: frames convert both ways; every bad item gets its MAV_MISSION code."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission.items import (
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    Jump,
    Land,
    Loiter,
    LoiterTurns,
    Mission,
    NavDelay,
    ReturnToLaunch,
    SetHome,
    Skipped,
    Waypoint,
    is_nav,
)
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.mission.parse import REFUSED, SKIPPED, interpret
from autopilot.core.mission.reader import MissionError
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
JUMP = mavlink.MAV_CMD_DO_JUMP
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
    "unknown command": (raw(mavlink.MAV_CMD_NAV_FOLLOW), E.MAV_MISSION_UNSUPPORTED, "NAV_FOLLOW"),
    "spline waypoint": (
        raw(mavlink.MAV_CMD_NAV_SPLINE_WAYPOINT),
        E.MAV_MISSION_UNSUPPORTED,
        "straight legs",
    ),
    "region of interest": (raw(mavlink.MAV_CMD_DO_SET_ROI), E.MAV_MISSION_UNSUPPORTED, "mount"),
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
    "yaw neither absolute nor relative": (
        raw(YAW, (10.0, 0.0, 1.0, 2.0)),
        E.MAV_MISSION_INVALID_PARAM4,
        "relative",
    ),
    "yaw rate negative": (raw(YAW, (10.0, -5.0, 1.0, 0.0)), E.MAV_MISSION_INVALID_PARAM2, "rate"),
    "yaw direction NaN": (raw(YAW, (10.0, 0.0, NAN, 1.0)), E.MAV_MISSION_INVALID_PARAM3, "dir"),
    "loiter time negative": (
        raw(mavlink.MAV_CMD_NAV_LOITER_TIME, (-5.0, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        ">= 0 s",
    ),
    "loiter time NaN": (
        raw(mavlink.MAV_CMD_NAV_LOITER_TIME, (NAN, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "number",
    ),
    "loiter too deep": (
        raw(mavlink.MAV_CMD_NAV_LOITER_UNLIM, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 400.0)),
        E.MAV_MISSION_INVALID_PARAM7,
        "depth",
    ),
    "land above the surface": (
        raw(mavlink.MAV_CMD_NAV_LAND, xyz=(0.0, 0.0, -2.0)),
        E.MAV_MISSION_INVALID_PARAM7,
        "surface",
    ),
    "nav delay NaN": (
        raw(mavlink.MAV_CMD_NAV_DELAY, (NAN, -1.0, -1.0, -1.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "number",
    ),
    "nav delay at a time of day": (
        raw(mavlink.MAV_CMD_NAV_DELAY, (-1.0, 12.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "UTC clock",
    ),
    "nav delay negative": (
        raw(mavlink.MAV_CMD_NAV_DELAY, (-3.0, -1.0, -1.0, -1.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        ">= 0 s",
    ),
    "condition delay NaN": (
        raw(mavlink.MAV_CMD_CONDITION_DELAY, (NAN, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "number",
    ),
    "condition delay negative": (
        raw(mavlink.MAV_CMD_CONDITION_DELAY, (-0.5, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        ">= 0 s",
    ),
    "condition delay infinite": (
        raw(mavlink.MAV_CMD_CONDITION_DELAY, (math.inf, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "number",
    ),
    "jump to itself": (raw(JUMP, (2.0, 1.0, 0.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "itself"),
    "jump to a missing item": (
        raw(JUMP, (7.0, 1.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "does not have",
    ),
    "jump target a fraction": (
        raw(JUMP, (0.5, 1.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "whole number",
    ),
    "jump target NaN": (raw(JUMP, (NAN, 1.0, 0.0, 0.0)), E.MAV_MISSION_INVALID_PARAM1, "number"),
    "jump repeat below -1": (
        raw(JUMP, (0.0, -2.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM2,
        "-1 to 32767",
    ),
    "jump repeat a fraction": (
        raw(JUMP, (0.0, 1.5, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM2,
        "whole number",
    ),
    "jump forever over no navigation item": (
        raw(JUMP, (1.0, -1.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "no navigation item",
    ),
    "set home neither here nor there": (
        raw(mavlink.MAV_CMD_DO_SET_HOME, (2.0, 0.0, 0.0, 0.0)),
        E.MAV_MISSION_INVALID_PARAM1,
        "use current",
    ),
    "set home above the surface": (
        raw(mavlink.MAV_CMD_DO_SET_HOME, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, -3.0)),
        E.MAV_MISSION_INVALID_PARAM7,
        "surface",
    ),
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


# --- the items ArduSub flies, and item 0 ------------------------------------------------------

LOITER_UNLIM = mavlink.MAV_CMD_NAV_LOITER_UNLIM
LOITER_TIME = mavlink.MAV_CMD_NAV_LOITER_TIME
GLOBAL_REL_INT = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


def test_loiters_keep_station_for_a_time_or_until_moved_on():
    assert only(raw(LOITER_UNLIM, (0.0, 0.0, 5.0, 0.0), local_int(3.0, 4.0, 6.0))) == Loiter(
        0, pytest.approx((3.0, 4.0, 6.0)), None
    )
    timed = only(raw(LOITER_TIME, (12.5, 0.0, 5.0, 0.0), local_int(3.0, 4.0, 6.0)))
    assert timed.duration == 12.5 and is_nav(timed)


def test_zero_latitude_and_longitude_mean_where_the_vehicle_is():
    """ArduSub's convention for a nav item without a location (do_loiter_unlimited and kin);
    in the local frame (0, 0) is the origin and stays a place."""
    here = raw(LOITER_UNLIM, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, -7.0), frame=GLOBAL_REL_INT)
    x, y, depth = only(here).position
    assert math.isnan(x) and math.isnan(y) and depth == pytest.approx(7.0)
    land = only(raw(mavlink.MAV_CMD_NAV_LAND, xyz=(0.0, 0.0, 0.0), frame=GLOBAL_REL_INT))
    assert isinstance(land, Land) and all(math.isnan(v) for v in land.position)
    assert only(raw(LOITER_UNLIM, (0.0,) * 4, (0.0, 0.0, 7.0))).position == (0.0, 0.0, 7.0)


def test_return_to_launch_land_and_delays():
    assert only(raw(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH)) == ReturnToLaunch(0)
    land = only(raw(mavlink.MAV_CMD_NAV_LAND, xyz=local_int(2.0, -3.0, 9.0)))
    assert land == Land(0, pytest.approx((2.0, -3.0)))  # the depth is not used: it surfaces
    assert only(raw(mavlink.MAV_CMD_NAV_DELAY, (4.0, -1.0, -1.0, -1.0))) == NavDelay(0, 4.0)
    delay = only(raw(mavlink.MAV_CMD_CONDITION_DELAY, (2.5, 0.0, 0.0, 0.0)))
    assert delay == ConditionDelay(0, 2.5) and not is_nav(delay)


def test_condition_yaw_relative_direction_and_rate_as_ardusub_reads_them():
    ccw = only(raw(YAW, (30.0, 10.0, -1.0, 1.0)))
    assert ccw == ConditionYaw(
        0, pytest.approx(math.radians(-30.0)), True, pytest.approx(0.1745, abs=1e-4)
    )
    assert only(raw(YAW, (30.0, 0.0, 1.0, 1.0))) == ConditionYaw(
        0, pytest.approx(math.radians(30.0)), True, None
    )
    absolute = only(raw(YAW, (90.0, 0.0, -1.0, 0.0)))  # direction ignored when absolute
    assert absolute == ConditionYaw(0, pytest.approx(math.pi / 2), False, None)


def test_jump_targets_and_repeats():
    items = [
        raw(seq=0),
        raw(seq=1, xyz=(1e4, 0.0, 5.0)),
        raw(JUMP, (0.0, 3.0, 0.0, 0.0), seq=2),
        raw(JUMP, (4.0, -1.0, 0.0, 0.0), seq=3),  # forward, forever: a go-to
        raw(seq=4),
    ]
    m = interpret(items, ORIGIN, LIMITS)
    assert m.items[2] == Jump(2, 0, 3) and m.items[3] == Jump(3, 4, -1)


def test_set_home_here_or_at_a_place():
    assert only(raw(mavlink.MAV_CMD_DO_SET_HOME, (1.0, 0.0, 0.0, 0.0))) == SetHome(0, None)
    nowhere = raw(mavlink.MAV_CMD_DO_SET_HOME, (0.0,) * 4, (0.0, 0.0, 0.0), frame=GLOBAL_REL_INT)
    assert only(nowhere) == SetHome(0, None)  # ArduSub: no location is "here" too
    there = only(raw(mavlink.MAV_CMD_DO_SET_HOME, (0.0,) * 4, local_int(5.0, 6.0, 2.0)))
    assert there == SetHome(0, pytest.approx((5.0, 6.0, 2.0)))


@pytest.mark.parametrize("command", sorted(SKIPPED))
def test_what_ardusub_stores_and_skips_is_accepted_and_marked_skipped(command):
    item = only(raw(command, (0.0, 0.0, 0.0, 0.0)))
    assert isinstance(item, Skipped) and item.command == command and item.reason
    assert item.nav == (command <= mavlink.MAV_CMD_NAV_LAST or command == 213)


@pytest.mark.parametrize("command", sorted(REFUSED))
def test_what_ardusub_flies_and_this_vehicle_cannot_is_refused(command):
    with pytest.raises(MissionError) as caught:
        only(raw(command))
    assert caught.value.code == mavlink.MAV_MISSION_UNSUPPORTED
    assert REFUSED[command] in caught.value.message


def qgc_home(alt: float = 12.0) -> RawMissionItem:
    """QGC's planned home: NAV_WAYPOINT in MAV_FRAME_GLOBAL, a land altitude above the sea."""
    return raw(
        WP,
        (0.0, 0.0, 0.0, 0.0),
        (ORIGIN.lat * 1e7, ORIGIN.lon * 1e7, alt),
        mavlink.MAV_FRAME_GLOBAL_INT,
    )


def test_under_ardupilots_convention_item_0_is_home_and_not_flown():
    items = [
        qgc_home(),
        raw(seq=1, xyz=local_int(4.0, 0.0, 2.0)),
        raw(JUMP, (1.0, 2.0, 0, 0), seq=2),
    ]
    m = interpret(items, ORIGIN, LIMITS, home_item=True)
    assert m.first_seq == 1 and [i.seq for i in m.items] == [1, 2]
    assert m.items[0].position == pytest.approx((4.0, 0.0, 2.0))
    assert m.index_of(1) == 0 and m.index_of(0) is None
    assert m.start_index(0) == 0  # a start at home is a start at the first item
    generic = interpret([replace(items[1], seq=0)], ORIGIN, LIMITS)
    assert generic.first_seq == 0 and generic.items[0].seq == 0


def test_home_is_checked_as_ardupilot_checks_it_and_never_as_a_place_to_go():
    interpret([qgc_home(alt=300.0)], ORIGIN, LIMITS, home_item=True)  # above the sea: fine
    interpret([raw(mavlink.MAV_CMD_NAV_FOLLOW)], ORIGIN, LIMITS, home_item=True)  # replaced
    bad = replace(qgc_home(), x=95e7)
    with pytest.raises(MissionError) as caught:
        interpret([bad, raw(seq=1)], ORIGIN, LIMITS, home_item=True)
    assert (caught.value.code, caught.value.seq) == (mavlink.MAV_MISSION_INVALID_PARAM5_X, 0)
    with pytest.raises(MissionError) as caught:
        interpret([replace(qgc_home(), z=NAN)], ORIGIN, LIMITS, home_item=True)
    assert caught.value.code == mavlink.MAV_MISSION_INVALID_PARAM7


def test_a_jump_to_home_is_refused_under_ardupilots_convention():
    items = [qgc_home(), raw(seq=1), raw(JUMP, (0.0, 1.0, 0.0, 0.0), seq=2)]
    with pytest.raises(MissionError) as caught:
        interpret(items, ORIGIN, LIMITS, home_item=True)
    assert (caught.value.code, caught.value.seq) == (mavlink.MAV_MISSION_INVALID_PARAM1, 2)
    assert "home" in caught.value.message
    items[0] = qgc_home(alt=-1.0)
    assert len(interpret(items, ORIGIN, LIMITS)) == 3  # generic: item 0 is a waypoint to jump to


def test_an_empty_mission_is_empty_under_either_convention():
    for home_item in (False, True):
        assert interpret([], ORIGIN, LIMITS, home_item) == Mission()
    assert len(interpret([qgc_home()], ORIGIN, LIMITS, home_item=True)) == 0


@pytest.mark.parametrize(
    ("centre", "radius", "accepted"),
    [((49_900.0, 0.0), 40_000.0, False), ((0.0, -30_000.0), -25_000.0, False),
     ((49_900.0, 0.0), 100.0, True), ((10_000.0, 10_000.0), 40_000.0, True)],
)  # fmt: skip
def test_a_loiter_whose_circle_leaves_the_range_is_refused(centre, radius, accepted):
    """LOITER_TURNS centred 49.9 km north with a 40 km radius reached 89.9 km, though the
    50 km range holds for every position: the whole circle is checked, not its centre."""
    item = raw(LOITER, (1.0, 0.0, radius, 0.0), local_int(*centre, 10.0))
    if accepted:
        assert isinstance(only(item), LoiterTurns)
        return
    with pytest.raises(MissionError) as refused:
        only(item)
    assert refused.value.code == mavlink.MAV_MISSION_INVALID_PARAM3
    assert "beyond the 50000 m range" in refused.value.message, refused.value.message
    assert f"reaches {max(map(abs, centre)) + abs(radius):.0f} m" in refused.value.message
