"""The commander: arming checks, modes and their references, failsafe reactions."""

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Commander
from autopilot.core.failsafe import Failsafes, GcsAction
from autopilot.core.mission import Jump, Mission, MissionLimits, ReturnToLaunch, SetHome, Waypoint
from autopilot.mavlink.mode_requests import ModeRequestError, decode_set_mode
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix

CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
FIX = NavFix(0.0, 1.0, 2.0, 3.0, 0.5)


def commander(gcs_action=GcsAction.WARN):
    fs = Failsafes(nav_timeout=1.0, gcs_timeout=5.0, gcs_action=gcs_action)
    c = Commander(MissionLimits(), fs)
    c.observe((1.0, 2.0, 3.0, 0.5))
    return c, fs


def test_arming_needs_a_fresh_fix():
    c, fs = commander()
    assert not c.arm().accepted
    fs.fix_received(0.0)
    assert c.arm().accepted and c.armed


def test_poshold_holds_the_pose_it_was_entered_at():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.POSHOLD)
    for t in (0.0, 10.0, 100.0):
        assert c.reference(t, FIX).pos == (1.0, 2.0, 3.0, 0.5)


def test_disarmed_means_zero_thrust_and_manual_with_neutral_sticks_too():
    c, fs = commander()
    fs.fix_received(0.0)
    c.set_mode(Mode.POSHOLD)
    assert c.reference(0.0, FIX) is None  # disarmed
    c.arm()
    c.set_mode(Mode.MANUAL)
    ref = c.reference(0.0, FIX)
    assert all(math.isnan(p) for p in ref.pos)  # no axis is tracked
    assert c.pilot_forces == (0.0, 0.0, 0.0, 0.0)


def test_guided_target_is_flown_smoothly_from_the_held_pose():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.GUIDED)
    assert c.guided_target(11.0, 2.0, 3.0, math.nan).accepted
    first = c.reference(0.0, FIX)
    assert first.pos[:3] == pytest.approx((1.0, 2.0, 3.0))  # no step into the observers
    later = c.reference(15.0, FIX)
    assert 1.0 < later.pos[0] < 11.0 and later.vel[0] > 0.0


def test_a_guided_target_sent_again_goes_on_with_the_move():
    """Scripts stream the same target at 1-20 Hz: each copy restarted the leg from rest, and
    the vehicle crawled 1 cm in 20 s. A copy changes nothing; a new target starts a leg."""
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.GUIDED)
    assert c.guided_target(11.0, 2.0, 3.0, math.nan).accepted
    t = 0.0
    while t < 15.0:
        c.reference(t, FIX)
        assert c.guided_target(11.0, 2.0, 3.0, math.nan).accepted  # streamed at 10 Hz
        t += 0.1
    streamed = c.reference(15.0, FIX)
    assert streamed.pos[0] > 4.0 and streamed.vel[0] > 0.1  # well on its way
    assert c.guided_target(11.0, 5.0, 3.0, math.nan).accepted  # a new target: a new leg
    turned = c.reference(15.0, FIX)
    assert turned.pos[:3] == pytest.approx(streamed.pos[:3], abs=0.05)


def test_guided_target_refused_outside_guided_or_out_of_range():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.POSHOLD)
    assert not c.guided_target(5.0, 0.0, 1.0, 0.0).accepted
    c.set_mode(Mode.GUIDED)
    assert not c.guided_target(math.nan, 0.0, 1.0, 0.0).accepted
    assert not c.guided_target(0.0, 0.0, 5000.0, 0.0).accepted


def test_surface_heads_for_zero_depth_and_leaves_the_horizontal_to_the_pilot():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.SURFACE)
    for k in range(2001):
        late = c.reference(0.1 * k, FIX)
    assert late.pos[2] == pytest.approx(0.0, abs=1e-6)
    assert math.isnan(late.pos[0]) and math.isnan(late.pos[1])
    assert late.pos[3] == pytest.approx(0.5)  # the heading is held
    assert c.pilot_forces[:2] == (0.0, 0.0)


def test_auto_needs_a_mission_and_then_flies_it():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    assert not c.set_mode(Mode.AUTO).accepted
    c.set_mission(Mission((Waypoint(0, (5.0, 2.0, 3.0), 0.0, 0.5),)))
    assert c.set_mode(Mode.AUTO).accepted
    c.reference(0.0, FIX)
    assert c.pop_reports()  # the item started


def test_navigation_failsafe_zeroes_thrust_until_an_explicit_mode_change():
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.POSHOLD)
    events = fs.check(2.0, armed=True)
    assert [e.kind for e in events] == ["nav"] and events[0].tripped
    assert c.reference(2.0, FIX) is None
    fs.fix_received(2.5)
    fs.check(2.6, armed=True)
    assert c.reference(2.6, FIX) is None  # latched: the fix alone does not resume flight
    c.set_mode(Mode.POSHOLD)
    assert c.reference(2.7, FIX) is not None


@pytest.mark.parametrize(
    ("action", "mode", "armed"),
    [
        (GcsAction.HOLD, Mode.ALT_HOLD, True),  # ArduSub's FS_GCS_ENABLE 3: depth hold
        (GcsAction.SURFACE, Mode.SURFACE, True),
        (GcsAction.DISARM, Mode.GUIDED, False),
        (GcsAction.WARN, Mode.GUIDED, True),
    ],
)
def test_gcs_loss_takes_the_configured_action(action, mode, armed):
    c, fs = commander(action)
    fs.fix_received(0.0)
    fs.gcs_heard(0.0)
    c.arm()
    c.set_mode(Mode.GUIDED)
    fs.fix_received(6.0)
    for event in fs.check(6.0, armed=True):
        c.failsafe(event)
    assert (c.mode, c.armed) == (mode, armed)


@pytest.mark.parametrize(
    ("p1", "p2", "p3", "mode"),
    [
        (CUSTOM, 3, 0, Mode.AUTO),
        (CUSTOM, 4, 4, Mode.AUTO),
        (CUSTOM, 4, 0, Mode.GUIDED),
        (CUSTOM, 4, 3, Mode.POSHOLD),  # MAVSDK's hold(): PX4's AUTO/LOITER
        (CUSTOM, 16, 0, Mode.POSHOLD),
        (CUSTOM, 19, 0, Mode.MANUAL),
        (CUSTOM, 9, 0, Mode.SURFACE),
    ],
)
def test_set_mode_decodes_ardusub_numbers_and_mavsdk_auto(p1, p2, p3, mode):
    assert decode_set_mode(p1, p2, p3) is mode


@pytest.mark.parametrize(
    ("p1", "p2", "p3"),
    [(0, 16, 0), (CUSTOM, 42, 0), (CUSTOM, 4, 5), (CUSTOM, 4, 6), (CUSTOM, 4, 2)],
)
def test_set_mode_refuses_what_is_no_mode(p1, p2, p3):
    """(4, 5) and (4, 6) are MAVSDK's return_to_launch() and land(): no such mode here, so
    refused, not taken for GUIDED (an RTL that held position in silence)."""
    with pytest.raises(ModeRequestError):
        decode_set_mode(p1, p2, p3)


@pytest.mark.parametrize(("surface", "mode"), [(False, Mode.AUTO), (True, Mode.SURFACE)])
def test_what_auto_does_at_the_end_is_a_setting(surface, mode):
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.surface_at_end = surface
    c.set_mission(Mission((Waypoint(0, (1.0, 2.0, 3.5), 0.0, 1.0),)))
    c.set_mode(Mode.AUTO)
    for k in range(400):
        c.reference(0.1 * k, FIX)
    assert c.mode is mode
    late = c.reference(200.0, FIX)
    assert late.pos[2] == pytest.approx(0.0 if surface else 3.5, abs=1e-6)


# Missions as ArduPilot runs them: seqs, resumes, restarts, jump counts and home.


def flown(c: Commander, until: float, dt: float = 0.05) -> list:
    """Fly the commander's reference with an ideal vehicle; every report on the way."""
    reports, fix, t = [], FIX, 0.0
    while t < until:
        ref = c.reference(t, fix)
        reports += c.pop_reports()
        if ref is not None:
            fix = NavFix(t, *ref.pos)
        t += dt
    return reports


def loop_mission() -> Mission:
    """Home is item 0 (not here); 1 -> 2 -> jump to 1 once -> 4."""
    return Mission(
        (
            Waypoint(1, (3.0, 2.0, 3.0), 0.0, 0.5),
            Waypoint(2, (3.0, 5.0, 3.0), 0.0, 0.5),
            Jump(3, 1, 1),
            Waypoint(4, (1.0, 2.0, 3.0), 0.0, 0.5),
        ),
        first_seq=1,
    )


def started(reports) -> list[int]:
    return [r.seq for r in reports if r.kind.name == "ITEM_STARTED"]


def armed_with(mission: Mission):
    c, fs = commander()
    fs.fix_received(0.0)
    c.arm()
    c.set_mission(mission)
    return c, fs


def test_mission_start_takes_a_seq_and_refuses_one_the_mission_has_not():
    c, _ = armed_with(loop_mission())
    assert not c.start_mission(7).accepted and c.mode is not Mode.AUTO
    assert c.start_mission(2).accepted and c.mode is Mode.AUTO
    assert started(flown(c, 5.0))[0] == 2
    assert c.start_mission(0).accepted  # home: the first item, as set_current_cmd(0)
    assert started(flown(c, 1.0)) == [1] and c.mission_seq == 1


def test_a_resume_keeps_the_jump_counts_and_a_restart_clears_them():
    c, _ = armed_with(loop_mission())
    c.start_mission()
    assert started(flown(c, 60.0))[:3] == [1, 2, 1]  # the jump spent
    assert c.jumps == {3: 1}
    c.set_mode(Mode.POSHOLD)
    assert c.set_current(2).accepted and c.mission_seq == 2  # where AUTO will go on
    c.set_mode(Mode.AUTO)
    assert started(flown(c, 60.0)) == [2, 4]  # no second jump
    c.start_mission()
    assert c.jumps == {} and started(flown(c, 60.0))[:3] == [1, 2, 1]


def test_set_current_refuses_what_is_no_item_and_changes_nothing():
    c, _ = armed_with(loop_mission())
    c.start_mission()
    flown(c, 2.0)
    before = (c.mission_seq, c.mode, c._flight)
    assert not c.set_current(9).accepted
    assert (c.mission_seq, c.mode, c._flight) == before


def test_auto_after_a_completed_mission_starts_it_over():
    c, _ = armed_with(Mission((Waypoint(0, (1.5, 2.0, 3.0), 0.0, 0.5),)))
    c.start_mission()
    assert any(r.kind.name == "MISSION_FINISHED" for r in flown(c, 30.0))
    c.set_mode(Mode.POSHOLD)
    c.set_mode(Mode.AUTO)
    assert started(flown(c, 1.0)) == [0] and c.mission_seq == 0


def test_a_mission_set_home_moves_the_commanders_home_and_rtl_goes_there():
    mission = Mission(
        (SetHome(1, (4.0, 4.0, 2.0)), Waypoint(2, (1.0, 2.0, 5.0), 0.0, 0.5), ReturnToLaunch(3)),
        first_seq=1,
    )
    c, _ = armed_with(mission)
    assert c.home == (0.0, 0.0, 0.0)
    c.start_mission()
    reports = flown(c, 120.0)
    assert c.home == (4.0, 4.0, 2.0)
    assert [r.seq for r in reports if r.kind.name == "HOME_SET"] == [1]
    assert c.last_reference.pos[:3] == pytest.approx((4.0, 4.0, 2.0))


LEG_SPEED = 0.5
DT = 0.1


def fly_until(c: Commander, fs: Failsafes, t: float, until: float, pose: list[float]) -> list:
    """An ideal vehicle on the reference, fixes arriving every tick: the references flown."""
    refs = []
    while t < until - 1e-9:
        fs.fix_received(t)
        fs.check(t, armed=True)
        ref = c.reference(t, NavFix(t, *pose))
        if ref is not None:
            refs.append(ref)
            pose[:] = [r if math.isfinite(r) else p for r, p in zip(ref.pos, pose, strict=True)]
        c.observe(tuple(pose))
        t = round(t + DT, 6)
    return refs


def latch_and_drift(c: Commander, fs: Failsafes, t: float, pose: list[float]) -> float:
    """3 s without a fix trips the latch; 15 s latched while a current pushes the vehicle 3 m
    east and 1 m north; then the fix is back. Returns the time after it all."""
    stall_end = t + 3.0
    while t < stall_end:  # no fix, so no control tick either
        fs.check(t, armed=True)
        t = round(t + DT, 6)
    assert fs.nav_latched
    fs.fix_received(t)
    fs.check(t, armed=True)
    for _ in range(150):
        assert c.reference(t, NavFix(t, *pose)) is None  # latched: zero thrust
        pose[0] += 1.0 / 150
        pose[1] += 3.0 / 150
        fs.fix_received(t)
        fs.check(t, armed=True)
        c.observe(tuple(pose))
        t = round(t + DT, 6)
    return t


@pytest.mark.parametrize("mode", [Mode.AUTO, Mode.GUIDED, Mode.POSHOLD])
def test_a_mode_entered_after_the_navigation_latch_starts_where_the_vehicle_is(mode):
    """A 3 s stall, 15 s latched while the vehicle drifts, then the mode again: the reference
    starts at the vehicle, at rest, and a mission's leg goes on at its speed (it sprinted at
    1.65 m/s against a 0.5 m/s leg when the plan's clock ran on through the latch)."""
    c, fs = commander()
    c.set_mission(Mission((Waypoint(0, (60.0, 2.0, 3.0), 0.0, 0.5),)))
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(mode)
    pose = [1.0, 2.0, 3.0, 0.5]
    t = 20.0
    fly_until(c, fs, 0.0, t, pose)
    t = latch_and_drift(c, fs, t, pose)
    drifted = tuple(pose)
    assert c.set_mode(mode).accepted
    resumed = fly_until(c, fs, t, t + 40.0, pose)
    first = resumed[0]
    assert first.pos == pytest.approx(drifted, abs=1e-6)  # no step: from where it is
    assert first.vel[:3] == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)  # from rest
    speeds = [math.hypot(*r.vel[:3]) for r in resumed]
    assert max(speeds) <= LEG_SPEED + 1e-9
    if mode is Mode.AUTO:
        assert resumed[-1].pos[0] > drifted[0] + 10.0  # the leg goes on from there


def test_a_mission_resumed_after_manual_goes_on_from_where_the_vehicle_is():
    c, fs = commander()
    c.set_mission(Mission((Waypoint(0, (60.0, 2.0, 3.0), 0.0, 0.5),)))
    fs.fix_received(0.0)
    c.arm()
    c.set_mode(Mode.AUTO)
    pose = [1.0, 2.0, 3.0, 0.5]
    fly_until(c, fs, 0.0, 20.0, pose)
    c.set_mode(Mode.MANUAL)
    fly_until(c, fs, 20.0, 35.0, pose)
    pose[1] += 3.0  # the pilot took it 3 m east
    c.observe(tuple(pose))
    drifted = tuple(pose)
    c.set_mode(Mode.AUTO)
    resumed = fly_until(c, fs, 35.0, 75.0, pose)
    assert resumed[0].pos == pytest.approx(drifted, abs=1e-6)
    assert max(math.hypot(*r.vel[:3]) for r in resumed) <= LEG_SPEED + 1e-9


@pytest.mark.parametrize(
    ("home", "words"),
    [
        ((0.0, 0.0, -10.0), "home 10 m above the surface"),
        ((0.0, 0.0, 5000.0), "home depth 5000 m is beyond the 1200 m depth limit"),
        ((60_000.0, 0.0, 5.0), "60000 m from the origin is beyond the 50000 m range"),
    ],
)
def test_a_home_refused_names_the_limit_that_refused_it(home, words):
    """An altitude of +10 or -5000 was refused as "beyond the 50000 m range"."""
    c, _ = commander()
    outcome = c.set_home(home)
    assert not outcome.accepted and words in outcome.text, outcome.text
    assert c.home == (0.0, 0.0, 0.0)  # nothing changed
