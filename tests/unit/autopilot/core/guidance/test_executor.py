"""The executor: items done in order, a consistent limited reference from any mission, jumps,
resumes and skipped items."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.reports import ReportKind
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
)
from auvlink.records import NavFix
from tests.unit.autopilot.core.guidance.flights import (
    DEG,
    LIMITS,
    NAN,
    Flight,
    assert_consistent_and_limited,
    fly_ideal,
    run,
    started_in_order,
    texts,
)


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


def test_every_item_is_done_in_order_and_navigation_items_start_in_turn(tour: Flight):
    """MISSION_CURRENT follows the navigation items (AP_Mission's current nav index); every
    item, DO items too, is reported reached once done, in order, as ArduSub does."""
    started = [e.seq for e in tour.events if e.kind is ReportKind.ITEM_STARTED]
    assert started == [0, 2, 4, 6, 7, 9]
    reached = [e.seq for e in tour.events if e.kind is ReportKind.ITEM_REACHED]
    assert reached == list(range(10))
    assert tour.events[-1].kind is ReportKind.MISSION_FINISHED and tour.events[-1].seq == 9
    progress = tour.guidance.progress
    assert progress.finished and progress.current_seq == 9
    assert [r.seq for r in progress.reached] == list(range(10))


def test_waypoint_hold_delays_the_next_item(tour: Flight):
    reached, started = tour.times(ReportKind.ITEM_REACHED), tour.times(ReportKind.ITEM_STARTED)
    there = np.linalg.norm(tour.pos[:, :3] - [-6.0, -1.0, 2.0], axis=1) < 1e-9
    arrived = tour.t[np.argmax(there)]
    assert reached[0] >= arrived + 1.0  # done (MISSION_ITEM_REACHED) after its 1 s hold
    assert started[2] == reached[0]  # and only then the next navigation item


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


def test_jumps_repeat_their_loop_and_say_so():
    mission = Mission(
        (
            Waypoint(0, (3.0, 0.0, 1.0), 0.0, 0.5),
            Waypoint(1, (3.0, 3.0, 1.0), 0.0, 0.5),
            Jump(2, 0, 2),
            Waypoint(3, (0.0, 0.0, 1.0), 0.0, 0.5),
        )
    )
    f = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    assert started_in_order(f) == [0, 1, 0, 1, 0, 1, 3]
    assert texts(f, ReportKind.NOTICE) == ["Mission: 2 Jump 1/2", "Mission: 2 Jump 2/2"]
    assert f.guidance.jumps == {2: 2}
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)


def test_a_jump_repeated_forever_flies_its_loop_without_end():
    loop = (Waypoint(0, (3.0, 0.0, 1.0), 0.0, 0.5), Waypoint(1, (0.0, 0.0, 1.0), 0.0, 0.5))
    f = run(Guidance(Mission((*loop, Jump(2, 0, -1))), (0.0, 0.0, 1.0, 0.0), LIMITS), 400.0)
    laps = started_in_order(f)
    assert len(laps) > 10 and laps == [0, 1] * (len(laps) // 2) + [0] * (len(laps) % 2)
    assert not f.guidance.finished and f.guidance.jumps == {}  # never counted


def test_jump_counts_survive_a_resume_and_home_item_missions_fly_from_seq_1():
    mission = Mission(
        (
            Waypoint(1, (2.0, 0.0, 1.0), 0.0, 0.5),
            Jump(2, 1, 1),
            Waypoint(3, (0.0, 0.0, 1.0), 0.0, 0.5),
        ),
        first_seq=1,
    )
    fresh = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    assert started_in_order(fresh) == [1, 1, 3]  # jumps once
    counts = {2: 1}  # the jump was spent before a pause
    resumed = run(Guidance(mission, (0.0, 0.0, 1.0, 0.0), LIMITS, start_seq=1, jumps=counts), 60)
    assert started_in_order(resumed) == [1, 3]  # the spent jump stays spent
    with pytest.raises(ValueError, match="start_seq"):
        Guidance(mission, (0.0, 0.0, 0.0, 0.0), LIMITS, start_seq=4)


def test_skipped_items_are_said_and_the_mission_flies_on():
    mission = Mission(
        (
            Skipped(0, mavlink.MAV_CMD_NAV_TAKEOFF, True, "ArduSub does not fly it"),
            Skipped(1, mavlink.MAV_CMD_DO_SET_SERVO, False, "no servo outputs"),
            Waypoint(2, (2.0, 0.0, 1.0), 0.0, 0.5),
        )
    )
    f = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    assert started_in_order(f) == [2]
    warnings = texts(f, ReportKind.WARNING)
    assert warnings == [
        "Mission: skipping item 0 (NAV_TAKEOFF): ArduSub does not fly it",
        "Mission: skipping item 1 (DO_SET_SERVO): no servo outputs",
    ]
    assert f.pos[-1, :3] == pytest.approx([2.0, 0.0, 1.0])


@given(
    st.lists(
        st.sampled_from(["wp", "loiter", "rtl", "land", "delay", "cdelay", "yaw", "ryaw", "home"]),
        min_size=1,
        max_size=6,
    ),
    st.floats(-150.0, 150.0),
)
@settings(max_examples=25, deadline=None)
def test_any_mix_of_the_new_items_gives_a_consistent_limited_reference(kinds, angle):
    items: list = []
    for k, kind in enumerate(kinds):
        seq = len(items)
        x, y, z = 3.0 * math.cos(k), 3.0 * math.sin(k), 1.0 + k % 3
        items.append(
            {
                "wp": Waypoint(seq, (x, y, z), 0.0, 0.5),
                "loiter": Loiter(seq, (x, -y, z), 1.0),
                "rtl": ReturnToLaunch(seq),
                "land": Land(seq, (y, x)),
                "delay": NavDelay(seq, 1.5),
                "cdelay": ConditionDelay(seq, 2.0),
                "yaw": ConditionYaw(seq, angle * DEG),
                "ryaw": ConditionYaw(seq, angle * DEG, relative=True, rate=0.1),
                "home": SetHome(seq, None),
            }[kind]
        )
    items.append(Waypoint(len(items), (1.0, 1.0, 1.0), 0.0, 0.5))
    # 10 ms: where one turn ends as the next begins the jerk reverses, which a central
    # difference over 40 ms would read as a 2e-3 acceleration error
    f = fly_ideal(Mission(tuple(items)), (0.0, 0.0, 2.0, 0.0), dt=0.01, after=1.0)
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)


def test_a_forward_and_back_jump_loop_ends_at_the_item_where_the_walk_gave_up():
    """Two jumps sending the walk to each other spend AP_Mission's 64 jumps before any item:
    the mission ends, and the report names the jump it ended at, not item -1."""
    mission = Mission(
        (Jump(1, 3, 100), Waypoint(2, (1.0, 0.0, 1.0), 0.0, 1.0), Jump(3, 1, 100)), first_seq=1
    )
    f = run(Guidance(mission, (0.0, 0.0, 1.0, 0.0), LIMITS), 1.0)
    assert texts(f, ReportKind.MISSION_FINISHED) == ["mission complete at item 1"]
    finished = [e for e in f.events if e.kind is ReportKind.MISSION_FINISHED]
    assert [e.seq for e in finished] == [1]
