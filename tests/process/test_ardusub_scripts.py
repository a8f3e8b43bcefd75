"""pymavlink scripts as ArduSub's developer docs write them, unchanged, against the real
`sitl` and `autopilot` processes with the ArduPilot identity: mode_mapping(), set_mode and
its ack, arducopter_arm() and motors_armed_wait(), a depth target in ALT_HOLD, a heading by
SET_ATTITUDE_TARGET, joystick driving by MANUAL_CONTROL and by RC override.

The simulator runs in lockstep, so simulation time runs far ahead of the wall clock; every
duration here is counted in the vehicle's time (telemetry time_boot_ms).
"""

import math
import time

import pytest
from pymavlink import mavutil
from pymavlink.quaternion import QuaternionBase

M = mavutil.mavlink


@pytest.fixture
def master(stack):
    """The ArduSub docs' `master`: a mavutil connection that has heard the vehicle."""
    stack.sitl("--lockstep")
    stack.autopilot("--identity", "ardupilot")
    m = stack.gcs()
    hb = m.wait_heartbeat(timeout=15)
    assert hb is not None and hb.autopilot == M.MAV_AUTOPILOT_ARDUPILOTMEGA
    # A vehicle that is up: the scripts run against one that has its first fix, as a real
    # ArduSub has its EKF before the pilot arms (before it, arming is refused, as there).
    wait(m, "LOCAL_POSITION_NED", lambda msg: True, timeout=15)
    return m


def wait(master, kind, condition, timeout=20.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        msg = master.recv_match(type=kind, blocking=True, timeout=0.5)
        if msg is not None and condition(msg):
            return msg
    raise AssertionError(f"no {kind} as wanted within {timeout} s")


def sim_ms(master) -> int:
    return wait(master, "LOCAL_POSITION_NED", lambda m: True).time_boot_ms


def after(master, kind, ms, condition=lambda m: True):
    """The first message of ``kind`` stamped ``ms`` or later that meets ``condition``."""
    return wait(master, kind, lambda m: m.time_boot_ms >= ms and condition(m))


def set_mode_as_the_docs_do(master, name):
    """ArduSub docs, 'Change flight mode': mode_mapping, set_mode_send, wait for the ack."""
    mode_id = master.mode_mapping()[name]
    master.mav.set_mode_send(master.target_system, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, mode_id)
    ack = wait(master, "COMMAND_ACK", lambda m: m.command == M.MAVLINK_MSG_ID_SET_MODE)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    wait(master, "HEARTBEAT", lambda m: m.custom_mode == mode_id)


def arm(master):
    master.arducopter_arm()
    master.motors_armed_wait()


def test_mode_mapping_gives_ardusub_names_and_set_mode_works_both_ways(master):
    wanted = {"MANUAL": 19, "STABILIZE": 0, "ALT_HOLD": 2, "POSHOLD": 16, "SURFACE": 9, "AUTO": 3}
    assert wanted.items() <= master.mode_mapping().items()
    set_mode_as_the_docs_do(master, "ALT_HOLD")
    master.set_mode("STABILIZE")  # mavutil's own: COMMAND_LONG DO_SET_MODE for ArduPilot
    ack = wait(master, "COMMAND_ACK", lambda m: m.command == M.MAV_CMD_DO_SET_MODE)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    wait(master, "HEARTBEAT", lambda m: m.custom_mode == 0)
    master.mav.set_mode_send(master.target_system, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 7)
    refused = wait(master, "COMMAND_ACK", lambda m: m.command == M.MAVLINK_MSG_ID_SET_MODE)
    assert refused.result == M.MAV_RESULT_DENIED  # CIRCLE: no such mode in 4 DOF
    assert wait(master, "HEARTBEAT", lambda m: True).custom_mode == 0


def test_depth_hold_flies_to_the_depth_target_and_the_heading_target(master):
    set_mode_as_the_docs_do(master, "ALT_HOLD")
    arm(master)
    master.mav.set_position_target_global_int_send(
        0, master.target_system, master.target_component,
        coordinate_frame=M.MAV_FRAME_GLOBAL_INT, type_mask=0xDFE,
        lat_int=0, lon_int=0, alt=-4.0, vx=0, vy=0, vz=0, afx=0, afy=0, afz=0, yaw=0, yaw_rate=0,
    )  # fmt: skip
    master.mav.set_attitude_target_send(
        0, master.target_system, master.target_component,
        type_mask=M.ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
        | M.ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
        | M.ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE
        | M.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE,
        q=QuaternionBase([math.radians(a) for a in (0, 0, 45)]),
        body_roll_rate=0, body_pitch_rate=0, body_yaw_rate=0, thrust=0,
    )  # fmt: skip
    settled = sim_ms(master) + 60_000
    depth = after(master, "GLOBAL_POSITION_INT", settled)
    assert depth.relative_alt / 1000.0 == pytest.approx(-4.0, abs=0.05)  # alt = -depth
    heading = after(master, "ATTITUDE", settled)
    assert math.degrees(heading.yaw) == pytest.approx(45.0, abs=1.0)


def test_a_gamepad_drives_by_manual_control_and_its_loss_is_the_pilot_failsafe(master):
    set_mode_as_the_docs_do(master, "STABILIZE")
    arm(master)
    start = wait(master, "LOCAL_POSITION_NED", lambda m: True)
    deadline = time.time() + 1.5
    while time.time() < deadline:  # a gamepad at 10 Hz: half forward (gain 0.5: a quarter)
        master.mav.manual_control_send(master.target_system, 500, 0, 500, 0, 0)
        time.sleep(0.1)
    moved = wait(master, "LOCAL_POSITION_NED", lambda m: m.x > start.x + 1.0)
    assert abs(moved.y - start.y) < 0.5  # forward is north at heading 0
    lost = wait(master, "STATUSTEXT", lambda m: "Lost manual control" in m.text, timeout=15)
    assert lost.severity == M.MAV_SEVERITY_CRITICAL
    master.motors_disarmed_wait()  # FS_PILOT_INPUT 2, ArduSub's default: disarm


def test_rc_override_drives_on_ardusub_channels(master):
    set_mode_as_the_docs_do(master, "ALT_HOLD")
    arm(master)
    start = wait(master, "LOCAL_POSITION_NED", lambda m: True)
    channels = [65535] * 18
    channels[5] = 1700  # channel 6: lateral, right
    deadline = time.time() + 1.5
    while time.time() < deadline:
        master.mav.rc_channels_override_send(
            master.target_system, master.target_component, *channels
        )
        time.sleep(0.1)
    moved = wait(master, "LOCAL_POSITION_NED", lambda m: m.y > start.y + 1.0)
    assert abs(moved.z - start.z) < 0.1  # depth held while the pilot drives sideways
