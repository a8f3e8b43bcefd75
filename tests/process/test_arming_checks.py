"""The pre-arm checks and what ground stations read of the navigation, on the real processes
over real UDP: an autopilot with no simulator yet has no fix, refuses to arm and says so, and
arms with ARMING_CHECK 0; with the ideal pose the EKF report is a perfect external source."""

from pymavlink import mavutil

from autopilot.mavlink.telemetry.ekf_status_report import IDEAL
from tests.support.gcs import param_set

M = mavutil.mavlink


def test_without_a_fix_arming_is_refused_with_its_text_and_arming_check_0_arms(stack):
    ap = stack.autopilot()
    texts: list[str] = []
    stack.gcs().message_hooks.append(
        lambda _, msg: msg.get_type() == "STATUSTEXT" and texts.append(msg.text)
    )
    stack.wait_heartbeat()
    report = stack.recv("EKF_STATUS_REPORT", 10.0)
    assert report is not None and report.flags == M.EKF_UNINITIALIZED
    assert stack.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_DENIED
    assert "Arming refused: no navigation fix" in texts
    status = stack.recv("SYS_STATUS", 5.0)
    assert not status.onboard_control_sensors_health & M.MAV_SYS_STATUS_PREARM_CHECK
    assert param_set(stack, "ARMING_CHECK", 0).param_value == 0
    assert stack.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
    assert ap.alive()


def test_with_the_ideal_pose_the_ekf_report_is_perfect_and_there_is_no_gps(stack):
    stack.sitl("--lockstep")
    stack.autopilot()
    stack.wait_heartbeat()
    report = stack.recv("EKF_STATUS_REPORT", 20.0, lambda m: m.flags != M.EKF_UNINITIALIZED)
    assert report is not None and report.flags == IDEAL
    assert report.velocity_variance == report.compass_variance == 0.0
    gps = stack.recv("GPS_RAW_INT", 5.0)
    assert gps is not None and gps.fix_type == M.GPS_FIX_TYPE_NO_GPS
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
