"""The navigation items ArduSub flies, each with the property that makes it what it is."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.reports import ReportKind
from autopilot.core.mission.items import (
    ChangeSpeed,
    Land,
    Loiter,
    LoiterTurns,
    Mission,
    NavDelay,
    ReturnToLaunch,
    SetHome,
    Waypoint,
)
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.mission.parse import interpret
from auvlink.geo import GeoOrigin
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from tests.unit.autopilot.core.guidance.flights import (
    LIMITS,
    NAN,
    assert_consistent_and_limited,
    fly_ideal,
    run,
    started_in_order,
    texts,
    wrapped,
)


def test_straight_leg_stays_on_the_segment_at_the_cruise_speed():
    mission = Mission((Waypoint(0, (20.0, 10.0, 5.0), 0.0, 0.5),))
    f = fly_ideal(mission, (0.0, 0.0, 0.0, 0.0))
    direction = np.array([20.0, 10.0, 5.0]) / np.linalg.norm([20.0, 10.0, 5.0])
    off_line = f.pos[:, :3] - np.outer(f.pos[:, :3] @ direction, direction)
    assert np.abs(off_line).max() < 1e-9
    speed = np.linalg.norm(f.vel[:, :3], axis=1)
    assert speed.max() == pytest.approx(LIMITS.cruise_speed)
    assert f.pos[-1, 3] == pytest.approx(math.atan2(10.0, 20.0))  # heading along the path


def test_waypoint_is_reached_only_inside_its_radius_after_the_reference_arrives():
    mission = Mission((Waypoint(0, (2.0, 0.0, 0.0), 3.0, 0.5), ChangeSpeed(1, 0.4)))
    g = Guidance(mission, (0.0, 0.0, 0.0, 0.0), LIMITS)
    at_target = NavFix(0.0, 2.0, 0.0, 0.0, 0.0)
    g.reference(0.0, at_target)
    g.reference(1.0, at_target)  # the vehicle is there, the reference is not yet
    assert g.progress.reached == ()
    far = NavFix(60.0, 1.0, 0.0, 0.0, 0.0)
    assert g.reference(60.0, far).pos[0] == pytest.approx(2.0)  # arrived, vehicle 1 m short
    assert g.reference(61.0, NavFix(61.0, NAN, 0.0, 0.0, 0.0)).pos[0] == pytest.approx(2.0)
    assert g.progress.reached == ()
    g.reference(62.0, NavFix(62.0, 1.6, 0.0, 0.0, 0.0))  # inside: the 3 s hold begins
    g.reference(64.9, at_target)
    assert g.progress.reached == () and g.progress.current_seq == 0
    g.reference(65.0, at_target)
    assert [(r.seq, r.t) for r in g.progress.reached] == [(0, 65.0), (1, 65.0)]
    assert g.progress.finished


def test_helix_starts_at_the_vehicle_bearing_and_depth_and_turns_clockwise():
    centre, radius, turns, end_depth = (1.0, 2.0), 5.0, 1.25, 10.0
    tangent_there = 0.7 + math.pi / 2  # so the heading needs no turn: it is the path's
    start = (1.0 + 8.0 * math.cos(0.7), 2.0 + 8.0 * math.sin(0.7), 4.0, tangent_there)
    mission = Mission((ChangeSpeed(0, 0.6), LoiterTurns(1, centre, turns, radius, end_depth)))
    f = fly_ideal(mission, start)
    rel = f.pos[:, :2] - centre
    rho = np.hypot(rel[:, 0], rel[:, 1])
    bearing = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    on_circle = np.abs(rho - radius) < 1e-9
    first = np.argmax(on_circle)
    assert np.all(on_circle[first:])  # the entry ends on the circle, the helix never leaves it
    assert bearing[first] == pytest.approx(0.7) and f.pos[first, 2] == pytest.approx(4.0)
    assert np.all(np.diff(bearing[first:]) >= -1e-12)  # clockwise seen from above
    assert bearing[-1] - 0.7 == pytest.approx(2 * math.pi * turns)
    assert f.pos[-1, 2] == pytest.approx(end_depth)
    depth_per_radian = (end_depth - 4.0) / (2 * math.pi * turns)
    np.testing.assert_allclose(
        f.pos[first:, 2] - 4.0, (bearing[first:] - 0.7) * depth_per_radian, atol=1e-9
    )
    speed = np.linalg.norm(f.vel[:, :3], axis=1)
    assert speed[first:].max() == pytest.approx(0.6)  # 3-D speed along the helix
    tangent = np.arctan2(f.vel[:, 1], f.vel[:, 0])
    cruising = (np.arange(len(speed)) >= first) & (speed > 0.5)
    np.testing.assert_allclose(wrapped(f.pos[cruising, 3] - tangent[cruising]), 0.0, atol=1e-9)


def test_paper_spiral_mission_flies_eq36():
    """Cruising, the reference is eq. 36 itself: on R = 10 m, 0.1 m/s around, 1 m/s down."""
    limits = MissionLimits.for_vehicle(load_vehicle("auv"))
    mission = interpret(paper_spiral_mission(depth=40.0), GeoOrigin(), limits)
    f = fly_ideal(mission, (0.0, 0.0, 0.0, 0.0), limits)
    x, y, z = f.pos[:, 0], f.pos[:, 1], f.pos[:, 2]
    cruising = np.linalg.norm(f.vel[:, :3], axis=1) > math.hypot(0.1, 1.0) - 1e-9
    assert cruising.sum() > 2000
    tau = z[cruising]  # eq. 36 reaches depth z at t = z s
    np.testing.assert_allclose(x[cruising], 10 * np.sin(0.01 * tau), atol=1e-9)
    np.testing.assert_allclose(y[cruising], 10 * np.cos(0.01 * tau), atol=1e-9)
    np.testing.assert_allclose(np.hypot(*f.vel[cruising, :2].T), 0.1)
    np.testing.assert_allclose(f.vel[cruising, 2], 1.0)
    np.testing.assert_allclose(f.pos[f.t > 30.0, 3], math.pi / 3)
    assert z[-1] == pytest.approx(40.0)


def test_tight_helix_is_slowed_to_stay_within_the_limits():
    mission = Mission((ChangeSpeed(0, 1.2), LoiterTurns(1, (0.0, 0.0), 1.0, 0.5, 2.0)))
    f = fly_ideal(mission, (0.5, 0.0, 1.0, 0.0))
    notices = [e for e in f.events if e.kind is ReportKind.NOTICE]
    assert len(notices) == 1 and notices[0].seq == 1 and "speed limited" in notices[0].text
    assert_consistent_and_limited(f, LIMITS, max_speed=1.2)


def test_loiter_time_keeps_station_for_its_time_after_arriving():
    mission = Mission((Loiter(0, (4.0, 0.0, 2.0), 7.5), Waypoint(1, (4.0, 4.0, 2.0), 0.0, 0.5)))
    f = fly_ideal(mission, (0.0, 0.0, 2.0, 0.0))
    there = np.linalg.norm(f.pos[:, :3] - [4.0, 0.0, 2.0], axis=1) < 1e-9
    arrived, left = f.t[np.argmax(there)], f.times(ReportKind.ITEM_STARTED)[1]
    assert left - arrived == pytest.approx(7.5, abs=0.02)
    assert np.all(there[(f.t >= arrived) & (f.t <= left)])
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)


def test_loiter_unlimited_holds_until_the_mission_is_moved_on():
    mission = Mission((Loiter(0, (NAN, NAN, 3.0), None), Waypoint(1, (9.0, 9.0, 2.0), 0.0, 0.5)))
    f = run(Guidance(mission, (1.0, 2.0, 0.0, 0.5), LIMITS), 300.0)
    assert not f.guidance.finished and f.guidance.progress.current_seq == 0
    assert f.guidance.progress.reached == ()  # ArduSub never verifies it
    assert f.pos[-1] == pytest.approx([1.0, 2.0, 3.0, 0.5])  # "here" horizontally, at 3 m


def test_return_to_launch_goes_straight_home_and_a_set_home_moves_it():
    mission = Mission(
        (
            Waypoint(0, (10.0, 0.0, 5.0), 0.0, 0.5),
            ReturnToLaunch(1),
            SetHome(2, (3.0, 4.0, 6.0)),
            Waypoint(3, (10.0, 10.0, 5.0), 0.0, 0.5),
            SetHome(4, None),  # here: (10, 10, 5)
            Waypoint(5, (0.0, 10.0, 8.0), 0.0, 0.5),
            ReturnToLaunch(6),
        )
    )
    f = fly_ideal(mission, (0.0, 0.0, 0.0, 0.0))
    started = f.times(ReportKind.ITEM_STARTED)
    first_rtl = (f.t >= started[1]) & (f.t <= f.times(ReportKind.ITEM_REACHED)[1])
    p = f.pos[first_rtl, :3]
    off_line = p - np.outer(p @ [1.0, 0.0, 0.5] / 1.25, [1.0, 0.0, 0.5])
    assert np.abs(off_line).max() < 1e-9  # on the line to home: the origin at the surface
    homes = [(e.seq, e.position) for e in f.events if e.kind is ReportKind.HOME_SET]
    assert homes == [(2, (3.0, 4.0, 6.0)), (4, pytest.approx((10.0, 10.0, 5.0)))]
    assert f.pos[-1, :3] == pytest.approx([10.0, 10.0, 5.0])  # the second RTL: the new home
    assert f.guidance.home == pytest.approx((10.0, 10.0, 5.0))
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)


def test_land_crosses_at_its_depth_then_rises_straight_to_the_surface():
    mission = Mission((Waypoint(0, (0.0, 0.0, 6.0), 0.0, 0.5), Land(1, (8.0, -6.0))))
    f = fly_ideal(mission, (0.0, 0.0, 6.0, 0.0))
    landing = f.t >= f.times(ReportKind.ITEM_STARTED)[1]
    p = f.pos[landing, :3]
    horizontal = np.linalg.norm(p[:, :2] - [8.0, -6.0], axis=1)
    crossing = horizontal > 1e-9
    assert np.all(p[crossing, 2] == pytest.approx(6.0))  # depth held while crossing
    assert np.all(np.diff(p[~crossing, 2]) <= 1e-12)  # then only up
    assert f.pos[-1, :3] == pytest.approx([8.0, -6.0, 0.0])
    assert f.pos[-1, 3] == pytest.approx(math.atan2(-6.0, 8.0))  # faced the crossing leg
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)


def test_nav_delay_holds_where_the_last_item_left_the_vehicle():
    mission = Mission(
        (Waypoint(0, (5.0, 0.0, 1.0), 0.0, 0.5), NavDelay(1, 12.0), ReturnToLaunch(2))
    )
    f = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    started = f.times(ReportKind.ITEM_STARTED)
    assert started[2] - started[1] == pytest.approx(12.0, abs=0.02)
    waiting = (f.t >= started[1]) & (f.t < started[2])
    assert np.ptp(f.pos[waiting], axis=0) == pytest.approx([0.0] * 4, abs=1e-12)


def test_a_helix_centred_where_the_vehicle_is_that_would_leave_the_range_is_skipped():
    """A NaN centre is known only when the item starts: there the whole circle is checked."""
    limits = MissionLimits(max_depth=300.0, max_range=1000.0)
    mission = Mission(
        (LoiterTurns(0, (NAN, NAN), 1.0, 300.0, 5.0), Waypoint(1, (800.0, 0.0, 5.0), 0.0, 1.0))
    )
    f = run(Guidance(mission, (900.0, 0.0, 5.0, 0.0), limits), 2.0)
    (warning,) = texts(f, ReportKind.WARNING)
    assert "circle reaches 1200 m from the origin, beyond the 1000 m range" in warning
    assert started_in_order(f) == [0, 1]  # skipped: the mission flies on
    assert np.abs(f.pos[:, 0] - 900.0).max() < 1.0  # never went out along a circle
