"""Guidance: a consistent, limited reference from any mission, and a vehicle that follows it.

The reference is checked as the controller uses it: velocity must be the derivative of position
and acceleration that of velocity (they are feedforward), everywhere including the switches
between legs, within the speed, acceleration and yaw limits. Closed-loop runs on the bundled
vehicle (thrust limits on, no noise) then measure how closely the vehicle flies the paths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autopilot.core.controller import make_controller
from autopilot.core.guidance import (
    Guidance,
    MissionReport,
    ReportKind,
    RestToRestProfile,
)
from autopilot.core.mission import (
    ChangeSpeed,
    ConditionYaw,
    LoiterTurns,
    Mission,
    MissionLimits,
    Waypoint,
    interpret,
)
from auvlink.geo import GeoOrigin
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState

LIMITS = MissionLimits(max_depth=300.0)
NAN = math.nan
DEG = math.pi / 180.0


@dataclass
class Flight:
    """The reference sampled every ``dt`` s while an ideal vehicle sits exactly on it."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    events: list[MissionReport]
    guidance: Guidance

    def times(self, kind: ReportKind) -> dict[int, float]:
        return {e.seq: e.t for e in self.events if e.kind is kind}


def fly_ideal(
    mission: Mission,
    start: tuple[float, float, float, float],
    limits: MissionLimits = LIMITS,
    dt: float = 0.01,
    after: float = 5.0,
    max_time: float = 900.0,
) -> Flight:
    guidance = Guidance(mission, start, limits)
    fix = NavFix(0.0, *start)
    rows, events, t_end = [], [], max_time
    k = 0
    while k * dt <= t_end:
        t = k * dt
        ref = guidance.reference(t, fix)
        rows.append((t, *ref.pos, *ref.vel, *ref.acc))
        events += guidance.pop_reports()
        if guidance.finished and t_end == max_time:
            t_end = t + after
        fix = NavFix(t, *ref.pos)
        k += 1
    assert guidance.finished, "mission did not finish"
    a = np.array(rows)
    return Flight(a[:, 0], a[:, 1:5], a[:, 5:9], a[:, 9:13], events, guidance)


def wrapped(d: np.ndarray) -> np.ndarray:
    return (d + np.pi) % (2 * np.pi) - np.pi


def central_difference(t: np.ndarray, y: np.ndarray, angular: bool = False) -> np.ndarray:
    d = y[2:] - y[:-2]
    if angular:
        d = wrapped(d)
    return d / (t[2:] - t[:-2])[:, None]


def assert_consistent_and_limited(f: Flight, limits: MissionLimits, max_speed: float) -> None:
    """Feedforward consistency (finite differences) and every limit, at every sample."""
    pos_rate = central_difference(f.t, f.pos[:, :3])
    yaw_rate = central_difference(f.t, f.pos[:, 3:], angular=True)
    vel_rate = central_difference(f.t, f.vel)
    np.testing.assert_allclose(pos_rate, f.vel[1:-1, :3], atol=1e-4)
    np.testing.assert_allclose(yaw_rate, f.vel[1:-1, 3:], atol=1e-4)
    # Where the jerk reverses (a profile ending as the next begins), the central difference
    # of velocity differs from the acceleration by up to jerk * dt / 2 although both are
    # exact: allow that, and no less than 2e-3.
    dt = float(np.diff(f.t).max())
    for axes, jerk in ((slice(0, 3), limits.jerk), (slice(3, 4), limits.yaw_jerk)):
        atol = max(2e-3, 1.05 * jerk * dt / 2)
        np.testing.assert_allclose(vel_rate[:, axes], f.acc[1:-1, axes], atol=atol)
    eps = 1e-9
    assert np.linalg.norm(f.vel[:, :3], axis=1).max() <= max_speed + eps
    assert np.linalg.norm(f.acc[:, :3], axis=1).max() <= limits.acceleration + eps
    assert np.abs(f.vel[:, 3]).max() <= limits.yaw_rate + eps
    assert np.abs(f.acc[:, 3]).max() <= limits.yaw_acceleration + eps
    assert np.all(f.pos[:, 3] > -np.pi) and np.all(f.pos[:, 3] <= np.pi)


def full_tour() -> Mission:
    """Every kind of item and transition: across +-pi, a helix with entry, speed and yaw modes."""
    return Mission(
        (
            Waypoint(0, (-6.0, -1.0, 2.0), 1.0, 0.5),  # bearing -170.5 deg; the start is at 170
            ChangeSpeed(1, 0.8),
            LoiterTurns(2, (0.0, 0.0), 0.75, 4.0, 6.0),  # along-path heading on the helix
            ConditionYaw(3, 179.0 * DEG),
            Waypoint(4, (3.0, 3.0, 6.0), 0.0, 0.5),
            ChangeSpeed(5, None),
            Waypoint(6, (3.0, 3.0, 9.0), 0.0, 0.5, yaw=-150.0 * DEG),  # vertical leg, new yaw
            LoiterTurns(7, (3.0, 0.0), 0.5, -2.0, 4.0),  # counter-clockwise, rising
            ChangeSpeed(8, 0.3),
            Waypoint(9, (3.0, 0.5, 4.0), 2.0, 0.3),  # a short leg
        )
    )


@pytest.fixture(scope="module")
def tour() -> Flight:
    return fly_ideal(full_tour(), (0.0, 0.0, 0.0, 170.0 * DEG))


def test_reference_is_consistent_and_within_limits(tour: Flight):
    assert_consistent_and_limited(tour, LIMITS, max_speed=0.8)


def test_every_item_starts_and_is_reached_in_order(tour: Flight):
    kinds = [(e.kind, e.seq) for e in tour.events if e.kind is not ReportKind.NOTICE]
    expected = []
    for seq in range(10):
        expected += [(ReportKind.ITEM_STARTED, seq), (ReportKind.ITEM_REACHED, seq)]
    assert kinds == [*expected, (ReportKind.MISSION_FINISHED, 9)]
    progress = tour.guidance.progress
    assert progress.finished and progress.current_seq == 9
    assert [r.seq for r in progress.reached] == list(range(10))


def test_waypoint_hold_delays_the_next_item(tour: Flight):
    reached, started = tour.times(ReportKind.ITEM_REACHED), tour.times(ReportKind.ITEM_STARTED)
    assert started[1] >= reached[0] + 1.0


def test_heading_turns_the_short_way_across_pi(tour: Flight):
    """From 170 deg to the first leg's -170.5 deg is 19.5 deg through 180, not 340.5."""
    first_leg = tour.t < tour.times(ReportKind.ITEM_REACHED)[0]
    psi = tour.pos[first_leg, 3]
    assert np.all(np.abs(psi) >= 170.0 * DEG - 1e-9)
    assert psi[-1] == pytest.approx(math.atan2(-1.0, -6.0), abs=1e-9)


def test_end_of_mission_holds_the_last_pose(tour: Flight):
    done = tour.t > tour.times(ReportKind.MISSION_FINISHED)[9]
    assert np.ptp(tour.pos[done], axis=0) == pytest.approx([0, 0, 0, 0], abs=1e-12)
    assert tour.pos[-1, :3] == pytest.approx([3.0, 0.5, 4.0])
    assert tour.pos[-1, 3] == pytest.approx(-150.0 * DEG)
    assert np.all(tour.vel[done] == 0.0) and np.all(tour.acc[done] == 0.0)


def test_straight_leg_stays_on_the_segment_at_the_cruise_speed():
    mission = Mission((Waypoint(0, (20.0, 10.0, 5.0), 0.0, 0.5),))
    f = fly_ideal(mission, (0.0, 0.0, 0.0, 0.0))
    direction = np.array([20.0, 10.0, 5.0]) / np.linalg.norm([20.0, 10.0, 5.0])
    off_line = f.pos[:, :3] - np.outer(f.pos[:, :3] @ direction, direction)
    assert np.abs(off_line).max() < 1e-9
    speed = np.linalg.norm(f.vel[:, :3], axis=1)
    assert speed.max() == pytest.approx(LIMITS.cruise_speed)
    assert f.pos[-1, 3] == pytest.approx(math.atan2(10.0, 20.0))  # heading along the path


@given(
    st.lists(
        st.tuples(
            st.integers(-4, 4), st.integers(-4, 4), st.integers(0, 4), st.floats(-180.0, 180.0)
        ),
        min_size=1,
        max_size=4,
    ),
    st.floats(0.2, 1.2),
    st.floats(0.5, 4.0),
    st.floats(0.25, 1.0),
    st.floats(-180.0, 180.0),
)
@settings(max_examples=25, deadline=None)
def test_random_missions_give_consistent_limited_references(points, speed, radius, turns, yaw):
    items = [ChangeSpeed(0, speed)]
    for x, y, z, psi in points:
        use_yaw = abs(psi) < 90.0  # half the waypoints keep the heading mode in force
        items.append(
            Waypoint(
                len(items), (2.0 * x, 2.0 * y, 2.0 * z), 0.0, 0.5, psi * DEG if use_yaw else NAN
            )
        )
    items.append(LoiterTurns(len(items), (1.0, -1.0), turns, radius, 3.0))
    items.append(ConditionYaw(len(items), yaw * DEG))
    items.append(LoiterTurns(len(items), (0.0, 0.0), turns, -radius, 1.0))
    f = fly_ideal(Mission(tuple(items)), (0.0, 0.0, 1.0, 0.0), dt=0.02, after=1.0)
    assert_consistent_and_limited(f, LIMITS, max_speed=speed)


@given(
    st.one_of(st.just(0.0), st.floats(1e-6, 200.0)),
    st.floats(0.05, 1.5),
    st.floats(0.05, 1.0),
    st.floats(0.05, 1.0),
)
def test_rest_to_rest_profile_respects_its_limits(length, speed, acc, jerk):
    p = RestToRestProfile.plan(length, speed, acc, jerk)
    tau = np.linspace(-1.0, p.duration + 1.0, 4001)
    s, v, a = np.array([p.at(x) for x in tau]).T
    assert s[0] == 0.0 and s[-1] == length and v[-1] == 0.0
    assert np.all(np.diff(s) >= -1e-12)
    assert v.max() <= speed + 1e-12 and np.abs(a).max() <= acc + 1e-12
    if p.duration > 0:
        assert np.abs(np.diff(a) / np.diff(tau)).max() <= jerk * 1.001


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
    g.reference(62.0, NavFix(62.0, 1.6, 0.0, 0.0, 0.0))
    assert [(r.seq, r.t) for r in g.progress.reached] == [(0, 62.0)]
    g.reference(64.9, at_target)
    assert g.progress.current_seq == 0
    g.reference(65.0, at_target)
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


def test_empty_mission_holds_the_start_pose():
    g = Guidance(Mission(), (1.0, 2.0, 3.0, 0.5), LIMITS)
    ref = g.reference(10.0, NavFix(10.0, 0.0, 0.0, 0.0, 0.0))
    assert ref.pos == (1.0, 2.0, 3.0, 0.5) and ref.vel == (0.0,) * 4
    assert g.finished and g.progress.current_seq == -1
    assert [e.kind for e in g.pop_reports()] == [ReportKind.MISSION_FINISHED]
    assert g.pop_reports() == []


def test_resuming_keeps_the_speed_and_heading_set_before():
    mission = Mission(
        (
            ChangeSpeed(0, 0.3),
            ConditionYaw(1, 1.0),
            Waypoint(2, (30.0, 0.0, 0.0), 0.0, 0.5),
        )
    )
    f_guidance = Guidance(mission, (0.0, 0.0, 0.0, 1.0), LIMITS, start_seq=2)
    refs = [f_guidance.reference(t, NavFix(t, 0, 0, 0, 1.0)) for t in np.arange(0.0, 60.0, 0.5)]
    assert max(math.hypot(*r.vel[:3]) for r in refs) == pytest.approx(0.3)
    assert all(r.pos[3] == pytest.approx(1.0) for r in refs)
    assert f_guidance.pop_reports()[0].seq == 2
    with pytest.raises(ValueError, match="start_seq"):
        Guidance(mission, (0.0, 0.0, 0.0, 0.0), LIMITS, start_seq=3)
    with pytest.raises(ValueError, match="start_pose"):
        Guidance(mission, (0.0, 0.0, 0.0, NAN), LIMITS)


# Closed loop on the bundled vehicle: thrust limits on, no noise.

VEHICLE = load_vehicle("auv")


def fly_closed_loop(mission: Mission, start: tuple[float, float, float, float], duration: float):
    guidance = Guidance(mission, start, MissionLimits.for_vehicle(VEHICLE))
    initial = VehicleState(0.0, *start, 0.0, 0.0, 0.0, 0.0)
    log = run_closed_loop(VEHICLE, make_controller(VEHICLE), guidance, duration, initial)
    return log, guidance.pop_reports(), guidance


def distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    u = np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(p - a - np.outer(u, ab), axis=1)


def test_closed_loop_waypoints_are_flown_within_20_cm_and_reached():
    waypoints = [
        Waypoint(1, (10.0, 0.0, 2.0), 1.0, 0.3),
        Waypoint(2, (10.0, 10.0, 5.0), 0.0, 0.3),
        Waypoint(3, (0.0, 10.0, 5.0), 0.0, 0.3, yaw=-90.0 * DEG),
        Waypoint(4, (0.0, 0.0, 1.0), 0.0, 0.3),
    ]
    mission = Mission((ChangeSpeed(0, 0.8), *waypoints))
    log, events, guidance = fly_closed_loop(mission, (0.0, 0.0, 0.0, 0.0), 120.0)
    assert guidance.finished
    started = {e.seq: e.t for e in events if e.kind is ReportKind.ITEM_STARTED}
    reached = {e.seq: e.t for e in events if e.kind is ReportKind.ITEM_REACHED}
    previous = np.zeros(3)
    worst = 0.0
    for wp in waypoints:
        target = np.array(wp.position)
        leg = (log.t >= started[wp.seq]) & (log.t <= reached[wp.seq])
        worst = max(worst, distance_to_segment(log.truth[leg, :3], previous, target).max())
        at_reach = np.searchsorted(log.t, reached[wp.seq])
        assert np.linalg.norm(log.truth[at_reach, :3] - target) <= wp.acceptance_radius
        previous = target
    assert worst < 0.2, f"cross-track error {worst:.3f} m"


def test_closed_loop_helix_within_5_cm_and_heading_within_1_degree():
    centre, radius, turns, end_depth, heading = np.array([0.0, 0.0]), 6.0, 1.0, 12.0, 30.0 * DEG
    mission = Mission(
        (
            ChangeSpeed(0, 0.6),
            ConditionYaw(1, heading),
            LoiterTurns(2, tuple(centre), turns, radius, end_depth),
        )
    )
    start = (2.0, 1.0, 3.0, 0.0)
    log, _, guidance = fly_closed_loop(mission, start, 90.0)
    assert guidance.finished
    ref_rho = np.hypot(*(log.reference[:, :2] - centre).T)
    helix = np.arange(len(log.t)) >= np.argmax(np.abs(ref_rho - radius) < 1e-9)
    rel = log.truth[helix, :2] - centre
    bearing = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    start_bearing, start_depth = math.atan2(start[1], start[0]), start[2]
    path_depth = start_depth + (bearing - start_bearing) / (2 * np.pi * turns) * (
        end_depth - start_depth
    )
    path_depth = np.clip(path_depth, start_depth, end_depth)
    radial = np.hypot(rel[:, 0], rel[:, 1]) - radius
    cross_track = np.hypot(radial, log.truth[helix, 2] - path_depth)
    assert cross_track.max() < 0.05, f"helix cross-track error {cross_track.max():.4f} m"
    settled = np.abs(wrapped(log.reference[:, 3] - heading)) < 1e-12
    heading_error = np.abs(wrapped(log.truth[settled, 3] - heading))
    assert settled.sum() > 1000
    assert heading_error.max() < 1.0 * DEG, f"heading error {heading_error.max() / DEG:.3f} deg"
