"""WP_YAW_BEHAVIOR and NAV_WAYPOINT's param4 under ArduPilot's convention: the heading on legs
turns as ArduSub's does, and a CONDITION_YAW heading holds through the waypoints after it."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.heading import WpYawBehavior
from autopilot.core.mission import interpret
from autopilot.mavlink.onboard import Onboard
from auvlink.geo import GeoOrigin
from auvlink.records import RawMissionItem
from auvlink.vehicle import load_vehicle
from tests.unit.autopilot.core.guidance.flights import LIMITS, run

START = (0.0, 0.0, 5.0, 0.5)  # facing 29 deg


def raw(seq: int, command: int, x: float = 0.0, y: float = 0.0, param1: float = 0.0):
    """A MISSION_ITEM_INT in LOCAL_NED as DroneKit's Commands carry it: param4 = 0."""
    return RawMissionItem(
        seq, mavlink.MAV_FRAME_LOCAL_NED, command, param1, 0.0, 0.0, 0.0,
        round(x * 1e4), round(y * 1e4), 5.0,
    )  # fmt: skip


def east_then_rtl(*before: RawMissionItem) -> list[RawMissionItem]:
    items = [raw(0, mavlink.MAV_CMD_NAV_WAYPOINT), *before]
    n = len(items)
    return [
        *items,
        raw(n, mavlink.MAV_CMD_NAV_WAYPOINT, 0.0, 20.0),
        raw(n + 1, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH),
    ]


def headings(items: list[RawMissionItem], behavior: WpYawBehavior) -> tuple[float, float]:
    """The heading at the end of the leg east, and at the end of the return."""
    mission = interpret(items, GeoOrigin(), LIMITS, home_item=True)
    flight = run(Guidance(mission, START, LIMITS, yaw_behavior=behavior), 300.0)
    reached = [e.t for e in flight.events if e.kind.name == "ITEM_REACHED"]
    at = [int(t / 0.02) - 1 for t in reached[-2:]]
    return float(flight.pos[at[0], 3]), float(flight.pos[at[1], 3])


def test_param4_0_does_not_mean_north_the_vehicle_faces_the_next_waypoint():
    east, back = headings(east_then_rtl(), WpYawBehavior.NEXT_WAYPOINT)
    assert east == pytest.approx(math.pi / 2, abs=1e-3)  # along the leg east, not north
    assert abs(back) == pytest.approx(math.pi / 2, abs=1e-3)  # facing home, west


def test_never_change_keeps_the_heading_and_except_rtl_keeps_it_on_the_return():
    assert headings(east_then_rtl(), WpYawBehavior.NEVER_CHANGE) == pytest.approx(
        (0.5, 0.5), abs=1e-3
    )
    east, back = headings(east_then_rtl(), WpYawBehavior.NEXT_WAYPOINT_EXCEPT_RTL)
    assert east == pytest.approx(math.pi / 2, abs=1e-3) and back == pytest.approx(east, abs=1e-3)


def test_a_condition_yaw_heading_holds_through_the_waypoints_after_it():
    """The paper's case: heading independent of the path, whatever WP_YAW_BEHAVIOR says."""
    yaw = raw(1, mavlink.MAV_CMD_CONDITION_YAW, param1=-45.0)
    east, back = headings(east_then_rtl(yaw), WpYawBehavior.NEXT_WAYPOINT)
    assert east == pytest.approx(-math.pi / 4, abs=1e-3) and back == pytest.approx(east, abs=1e-3)


def test_wp_yaw_behavior_takes_0_to_2_and_refuses_the_gps_course_with_a_text():
    v = Onboard.build(load_vehicle("auv"))
    assert v.params.set("WP_YAW_BEHAVIOR", 0) == 0
    assert v.commander.context.wp_yaw_behavior is WpYawBehavior.NEVER_CHANGE
    with pytest.raises(ValueError, match="WP_YAW_BEHAVIOR"):  # 3: no GPS course to face
        v.params.set("WP_YAW_BEHAVIOR", 3)
    assert v.commander.context.wp_yaw_behavior is WpYawBehavior.NEVER_CHANGE  # unchanged
