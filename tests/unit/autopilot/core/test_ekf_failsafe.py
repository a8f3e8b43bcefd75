"""ArduSub's EKF failsafe on the estimator (FS_EKF_ACTION, FS_EKF_THRESH) and the pre-arm checks
behind ARMING_CHECK, in simulation time on a Navigator fed by hand; the refusal as a ground
station reads it, in real MAVLink bytes."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from autopilot.core.ekf_failsafe import BAD_FOR_S, CHECK_PERIOD_S, EKF_BAD_TEXT, EkfAction
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from auvlink.mavlink.statustext import TextAssembler
from auvlink.nav_readings import DvlReading
from auvlink.vehicle import load_vehicle
from tests.support.navigation import H, at_rest, started

M = mavlink
AUV = load_vehicle("auv")
GOOD_HEADING_SD = 0.1
"""NAV_HDG_ERR_MAX's default: the heading's SD (a few mrad) far under it."""
BAD_HEADING_SD = 0.001
"""NAV_HDG_ERR_MAX under the heading's SD: the uncertainty well over FS_EKF_THRESH."""
ONE_CHECK = CHECK_PERIOD_S + H
"""Long enough for the 10 Hz check to run once."""


def within_a_check_of(t: float, when: float) -> bool:
    return when - H / 2 <= t <= when + ONE_CHECK


def flying(action: EkfAction = EkfAction.WARN):
    """An armed vehicle on a good estimate at t = 3 s."""
    v = Onboard.build(AUV)
    v.navigator = started(3.0)
    v.failsafes.ekf.action = action
    v.failsafes.fix_received(0.0)
    v.failsafes.check(0.0, False, 0.0)
    assert v.commander.arm().accepted
    return v


def run(v: Onboard, until: float) -> list[tuple[float, object]]:
    """Tick to ``until`` as the process does: estimator, failsafes, commander; the changes."""
    changes = []
    nav = v.navigator
    while nav.t < until - H / 2:
        at_rest(nav, nav.t + H)
        for change in v.failsafes.check(0.0, v.commander.armed, 0.0):
            v.commander.failsafe(change)
            changes.append((nav.t, change))
    return changes


@pytest.mark.timeout(30)
def test_a_bad_estimate_trips_after_2_s_of_simulation_time_once_and_warns():
    v = flying()
    nav = v.navigator
    good_t = nav.t  # flying() checked it here
    nav.heading_sd_limit = BAD_HEADING_SD
    assert run(v, good_t + BAD_FOR_S - 2 * H) == []  # bad, not yet for 2 solid seconds
    ((t, change),) = run(v, good_t + BAD_FOR_S + 1.0)
    assert within_a_check_of(t, good_t + BAD_FOR_S)
    assert (change.kind, change.tripped, change.text) == ("ekf", True, EKF_BAD_TEXT)
    assert change.severity == M.MAV_SEVERITY_WARNING
    assert v.failsafes.ekf.bad and v.failsafes.in_force and "ekf" in v.failsafes.state
    assert v.commander.armed  # FS_EKF_ACTION 1 warns only


@pytest.mark.timeout(30)
def test_one_good_check_restarts_the_2_s_and_a_good_estimate_clears_it():
    v = flying()
    nav = v.navigator
    nav.heading_sd_limit = BAD_HEADING_SD
    run(v, nav.t + 1.5)
    nav.heading_sd_limit = GOOD_HEADING_SD
    run(v, nav.t + ONE_CHECK)  # one good check (at most ONE_CHECK before now)
    nav.heading_sd_limit = BAD_HEADING_SD
    restarted = nav.t - ONE_CHECK
    assert run(v, restarted + BAD_FOR_S - H) == []
    ((t, _),) = run(v, restarted + BAD_FOR_S + 2 * ONE_CHECK)
    assert restarted + BAD_FOR_S - H / 2 <= t <= restarted + BAD_FOR_S + 2 * ONE_CHECK
    nav.heading_sd_limit = GOOD_HEADING_SD
    ((_, cleared),) = run(v, nav.t + ONE_CHECK)
    assert not cleared.tripped and not v.failsafes.ekf.bad and not v.failsafes.in_force


@pytest.mark.timeout(30)
def test_fs_ekf_action_2_disarms_and_0_never_trips():
    v = flying(EkfAction.DISARM)
    v.navigator.heading_sd_limit = BAD_HEADING_SD
    run(v, v.navigator.t + BAD_FOR_S + 0.5)
    assert not v.commander.armed
    off = flying(EkfAction.DISABLED)
    off.navigator.heading_sd_limit = BAD_HEADING_SD
    assert run(off, off.navigator.t + 3 * BAD_FOR_S) == [] and off.commander.armed


@pytest.mark.timeout(30)
def test_a_compass_test_ratio_over_the_threshold_is_bad_as_ardusubs_check():
    v = flying()
    health = v.navigator.health()
    assert not v.failsafes.ekf.over(health)
    health.compass_variance = v.failsafes.ekf.threshold
    assert v.failsafes.ekf.over(health)
    health.compass_variance, health.velocity_variance = 0.0, float("nan")
    assert v.failsafes.ekf.over(health)


@pytest.mark.timeout(30)
def test_the_ideal_pose_has_nothing_to_judge():
    v = Onboard.build(AUV)
    assert v.failsafes.ekf.check(True) is None and v.failsafes.ekf.arming_problem() is None


@pytest.mark.timeout(30)
def test_a_disarmed_vehicle_is_not_judged_and_a_disarm_clears_the_failsafe():
    v = flying()
    v.commander.disarm()
    v.navigator.heading_sd_limit = BAD_HEADING_SD
    assert run(v, v.navigator.t + 3 * BAD_FOR_S) == []  # converging after a start: no alarm
    v.failsafes.ekf.action = EkfAction.WARN
    v.commander.armed = True
    run(v, v.navigator.t + BAD_FOR_S + ONE_CHECK)
    assert v.failsafes.ekf.bad
    v.commander.disarm()
    ((_, cleared),) = run(v, v.navigator.t + ONE_CHECK)
    assert not cleared.tripped and not v.failsafes.in_force


# --- pre-arm checks and ARMING_CHECK ----------------------------------------------------------


def on_the_surface(nav=None) -> Onboard:
    v = Onboard.build(AUV)
    v.navigator = nav if nav is not None else started(3.0)
    v.failsafes.fix_received(0.0)
    v.failsafes.check(0.0, False, 0.0)
    return v


def arm_over_mavlink(v: Onboard, force: bool = False) -> tuple[int, list[str]]:
    """COMMAND_LONG ARM as a ground station packs it: the ack's result and the texts back."""
    gcs, vehicle = M.MAVLink(None, 255, 190), M.MAVLink(None, 1, 1)
    cmd = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 21196 if force else 0, 0, 0, 0, 0, 0
    )
    out = GroundStationService(v).handle(vehicle.parse_buffer(cmd.pack(gcs))[0], 0.0)
    back = [gcs.parse_buffer(m.pack(vehicle))[0] for m in out]
    (ack,) = [m for m in back if m.get_type() == "COMMAND_ACK"]
    assembler = TextAssembler()
    texts = [assembler.add(m) for m in back if m.get_type() == "STATUSTEXT"]
    return ack.result, [t for t in texts if t is not None]


@pytest.mark.timeout(30)
def test_arming_is_refused_while_the_estimate_is_not_good_with_ardupilots_prearm_text():
    nav = started(3.0)
    nav.position_sd_limit = 0.1  # NAV_POS_ERR_MAX under the position's SD
    v = on_the_surface(nav)
    result, texts = arm_over_mavlink(v)
    assert result == M.MAV_RESULT_DENIED
    assert len(texts) == 1 and texts[0].startswith("PreArm: EKF uncertainty")
    assert not v.commander.armed
    nav.position_sd_limit = 5.0
    assert arm_over_mavlink(v)[0] == M.MAV_RESULT_ACCEPTED and v.commander.armed


@pytest.mark.timeout(30)
def test_a_velocity_test_ratio_over_fs_ekf_thresh_refuses_arming_with_its_name():
    nav = at_rest(started(3.0), 3.01, sensors=())
    nav.fuse_dvl(DvlReading(nav.t, 0.3, 0.0, 0.0))  # a gated DVL outlier: ratio over 1
    v = on_the_surface(nav)
    assert arm_over_mavlink(v) == (M.MAV_RESULT_DENIED, ["PreArm: EKF velocity variance"])


@pytest.mark.timeout(30)
def test_arming_check_0_or_the_force_value_skips_the_checks_and_other_bits_pick_them():
    nav = started(3.0)
    nav.position_sd_limit = 0.1
    v = on_the_surface(nav)
    assert arm_over_mavlink(v, force=True)[0] == M.MAV_RESULT_ACCEPTED
    v.commander.disarm()
    v.commander.arming.mask = 256  # the battery alone: the estimate is not looked at
    assert arm_over_mavlink(v)[0] == M.MAV_RESULT_ACCEPTED
    v.commander.disarm()
    v.commander.arming.mask = 16  # INS: the navigation
    assert arm_over_mavlink(v)[0] == M.MAV_RESULT_DENIED
    v.commander.arming.mask = 0
    assert arm_over_mavlink(v)[0] == M.MAV_RESULT_ACCEPTED


@pytest.mark.timeout(30)
def test_without_a_fix_arming_is_refused_unless_arming_check_is_0():
    v = Onboard.build(AUV)
    assert arm_over_mavlink(v) == (M.MAV_RESULT_DENIED, ["Arming refused: no navigation fix"])
    v.params.load({"ARMING_CHECK": 0})
    assert v.commander.arming.mask == 0
    assert arm_over_mavlink(v)[0] == M.MAV_RESULT_ACCEPTED
