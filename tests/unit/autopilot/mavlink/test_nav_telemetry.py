"""What ground stations read of the navigation: EKF_STATUS_REPORT, GPS_RAW_INT and SYS_STATUS's
sensor bits, built from a real Onboard with a Navigator fed by hand and sent through real
MAVLink 2 bytes, parsed as ArduPilot's dialect (ground stations that speak ArduPilot do)."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from autopilot.core.controller import ControlOutput
from autopilot.mavlink import telemetry
from autopilot.mavlink.data_streams import request_data_stream
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.telemetry.ekf_status_report import IDEAL
from autopilot.mavlink.telemetry.gps_raw_int import GPS_TIMEOUT_S
from auvlink.geo import GeoOrigin
from auvlink.mavlink import nav_sensors as codec
from auvlink.nav_readings import DvlReading, GpsFix, UsblFix
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from tests.support.navigation import at_rest, started

M = mavlink
AUV = load_vehicle("auv")
ZERO = (0.0, 0.0, 0.0, 0.0)
ESTIMATE_GOOD = (
    M.EKF_ATTITUDE | M.EKF_VELOCITY_HORIZ | M.EKF_VELOCITY_VERT | M.EKF_POS_HORIZ_REL
    | M.EKF_POS_HORIZ_ABS | M.EKF_POS_VERT_ABS | M.EKF_PRED_POS_HORIZ_REL
    | M.EKF_PRED_POS_HORIZ_ABS
)  # fmt: skip
NAV_SENSORS = (
    M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | M.MAV_SYS_STATUS_SENSOR_3D_MAG | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
)  # fmt: skip
GPS_BIT, AHRS_BIT = M.MAV_SYS_STATUS_SENSOR_GPS, M.MAV_SYS_STATUS_AHRS
PREARM_BIT = M.MAV_SYS_STATUS_PREARM_CHECK


def wire(msg):
    """The message as an ArduPilot ground station decodes it."""
    return M.MAVLink(None, 255, 190).parse_buffer(msg.pack(M.MAVLink(None, 1, 1)))[0]


def sent(v: Onboard, name: str):
    return wire(telemetry.build(name, v))


def vehicle(nav=None, fix_at: float | None = 0.0) -> Onboard:
    """A vehicle with ``nav`` as its estimator (None: the ideal pose) and its last fix at
    ``fix_at`` (None: never a fix)."""
    v = Onboard.build(AUV)
    v.navigator = nav
    v.sim_t = nav.t if nav is not None else 1.0
    if fix_at is not None:
        v.failsafes.fix_received(fix_at)
        v.failsafes.check(fix_at, False, 0.0)
        v.fix = NavFix(v.sim_t, 0.0, 0.0, 0.2, 0.0)
        v.output = ControlOutput(v.sim_t, ZERO, ZERO, (0.0,) * 8, False, ZERO, ZERO, ZERO)
    return v


# --- EKF_STATUS_REPORT ------------------------------------------------------------------------


def test_a_healthy_estimate_reports_every_flag_dronekit_and_qgc_look_for():
    report = sent(vehicle(started(3.0)), "EKF_STATUS_REPORT")
    assert report.flags == ESTIMATE_GOOD
    assert report.flags & M.EKF_PRED_POS_HORIZ_ABS  # DroneKit's is_armable
    assert not report.flags & (M.EKF_CONST_POS_MODE | M.EKF_UNINITIALIZED)
    assert report.velocity_variance < 0.1 and report.compass_variance < 0.1


def test_before_the_first_fix_the_filter_is_uninitialised_and_flags_nothing_else():
    assert sent(vehicle(fix_at=None), "EKF_STATUS_REPORT").flags == M.EKF_UNINITIALIZED


def test_the_ideal_pose_is_a_perfect_external_source_while_fixes_come():
    v = vehicle()
    report = sent(v, "EKF_STATUS_REPORT")
    assert report.flags == IDEAL == ESTIMATE_GOOD
    assert (report.velocity_variance, report.pos_horiz_variance, report.compass_variance) == (
        0,
        0,
        0,
    )
    v.failsafes.check(5.0, False, 5.0)  # no fix for 5 s: the navigation failsafe's loss
    assert sent(v, "EKF_STATUS_REPORT").flags == 0


def test_imu_and_compass_alone_are_constant_position_mode_without_a_position():
    report = sent(vehicle(started(3.0, sensors=("compass",))), "EKF_STATUS_REPORT")
    assert report.flags & M.EKF_CONST_POS_MODE and report.flags & M.EKF_ATTITUDE
    assert not report.flags & (M.EKF_POS_HORIZ_ABS | M.EKF_PRED_POS_HORIZ_ABS | M.EKF_POS_VERT_ABS)


def test_a_dvl_without_a_fix_gives_relative_position_and_never_absolute():
    report = sent(vehicle(started(3.0, sensors=("compass", "depth", "dvl"))), "EKF_STATUS_REPORT")
    assert report.flags & M.EKF_POS_HORIZ_REL and report.flags & M.EKF_VELOCITY_HORIZ
    assert not report.flags & (M.EKF_POS_HORIZ_ABS | M.EKF_PRED_POS_HORIZ_ABS)
    assert not report.flags & M.EKF_CONST_POS_MODE


def test_a_bad_velocity_drops_its_flags_and_an_outlier_shows_in_its_test_ratio():
    nav = at_rest(started(3.0), 3.01, sensors=())
    assert not nav.fuse_dvl(DvlReading(nav.t, 1.5, 0.0, 0.0))  # 1.5 m/s at rest: gated
    report = sent(vehicle(nav), "EKF_STATUS_REPORT")
    assert report.velocity_variance > 1.0  # EKF3's test ratio: over the gate
    assert report.flags & M.EKF_VELOCITY_HORIZ  # the gated reading changed nothing else
    nav.velocity_sd_limit = 0.01  # NAV_VEL_ERR_MAX under the velocity's SD: a bad estimate
    flags = sent(vehicle(nav), "EKF_STATUS_REPORT").flags
    assert not flags & (M.EKF_VELOCITY_HORIZ | M.EKF_VELOCITY_VERT)
    assert flags & M.EKF_ATTITUDE and flags & M.EKF_POS_HORIZ_ABS


def test_a_depth_sensor_silent_5_s_times_the_vertical_position_out():
    nav = at_rest(started(3.0), 7.9, sensors=("compass", "dvl", "gps"))
    assert sent(vehicle(nav), "EKF_STATUS_REPORT").flags & M.EKF_POS_VERT_ABS  # 4.9 s
    at_rest(nav, 8.1, sensors=("compass", "dvl", "gps"))
    assert not sent(vehicle(nav), "EKF_STATUS_REPORT").flags & M.EKF_POS_VERT_ABS


def test_ekf_status_report_is_in_ardusubs_extra3_group():
    v = vehicle(started(1.0))
    assert v.streams.interval_us("EKF_STATUS_REPORT") == 1_000_000
    request_data_stream(
        v, M.MAVLink_request_data_stream_message(1, 1, M.MAV_DATA_STREAM_EXTRA3, 3, 1)
    )
    assert v.streams.interval_us("EKF_STATUS_REPORT") == round(1e6 / 2.0)  # 3 Hz, 2 Hz wall cap
    request_data_stream(
        v, M.MAVLink_request_data_stream_message(1, 1, M.MAV_DATA_STREAM_EXTRA3, 0, 0)
    )
    assert v.streams.interval_us("EKF_STATUS_REPORT") == -1


# --- GPS_RAW_INT -----------------------------------------------------------------------------


def test_gps_raw_int_has_a_3d_fix_at_the_surface_and_no_fix_once_it_stops():
    nav = started(3.0)
    gps = sent(vehicle(nav), "GPS_RAW_INT")
    assert gps.fix_type == M.GPS_FIX_TYPE_3D_FIX
    assert gps.lat == pytest.approx(36.7e7, abs=0.01e7) and gps.alt == pytest.approx(-200, abs=5)
    at_rest(nav, 3.0 + GPS_TIMEOUT_S - 0.1, sensors=("compass", "depth", "dvl"))
    assert sent(vehicle(nav), "GPS_RAW_INT").fix_type == M.GPS_FIX_TYPE_3D_FIX
    at_rest(nav, 3.0 + GPS_TIMEOUT_S + 0.2, sensors=("compass", "depth", "dvl"))
    dived = sent(vehicle(nav), "GPS_RAW_INT")
    assert dived.fix_type == M.GPS_FIX_TYPE_NO_FIX  # the receiver is there, without a fix
    assert (dived.lat, dived.lon, dived.satellites_visible) == (0, 0, 0)


def test_gps_raw_int_passes_the_receivers_satellites_dilution_and_accuracy_through():
    """As AP_GPS does with a GPS_INPUT receiver: satellites_visible, HDOP/VDOP x 100 as eph/epv
    and the horizontal accuracy in mm, from the receiver's last GPS_INPUT (here the
    simulator's, through real bytes); the acoustic positioner's GPS_INPUT is not a GPS's."""
    origin = GeoOrigin()
    gps_input = codec.encode_gps(GpsFix(3.0, 1.0, 2.0), origin, 2.0, satellites=12)
    usbl_input = codec.encode_usbl(UsblFix(3.0, 1.0, 2.0, 30.0, 30.1), origin, 3.0)
    assert codec.decode_gps_report(wire(usbl_input)) is None
    v = vehicle(started(3.0))
    unknown = sent(v, "GPS_RAW_INT")  # a 3D fix, no report kept: satellites unknown
    assert (unknown.satellites_visible, unknown.eph, unknown.h_acc) == (255, 0xFFFF, 0)
    v.gps_report = codec.decode_gps_report(wire(gps_input))
    gps = sent(v, "GPS_RAW_INT")
    assert (gps.satellites_visible, gps.eph, gps.epv, gps.h_acc) == (12, 100, 100, 2000)
    assert (gps.vel, gps.cog) == (0xFFFF, 0xFFFF)


def test_gps_raw_int_says_no_gps_until_a_receiver_spoke_and_with_the_ideal_pose():
    assert sent(vehicle(started(3.0, sensors=("compass", "dvl"))), "GPS_RAW_INT").fix_type == 0
    assert sent(vehicle(), "GPS_RAW_INT").fix_type == M.GPS_FIX_TYPE_NO_GPS


# --- SYS_STATUS ------------------------------------------------------------------------------


def test_sys_status_has_the_navigation_sensors_healthy_with_a_good_estimate():
    s = sent(vehicle(started(3.0)), "SYS_STATUS")
    present, healthy = s.onboard_control_sensors_present, s.onboard_control_sensors_health
    wanted = NAV_SENSORS | GPS_BIT | AHRS_BIT | PREARM_BIT
    assert present & wanted == wanted and healthy & wanted == wanted
    assert s.onboard_control_sensors_enabled == present


def test_sys_status_under_water_keeps_the_gps_present_and_unhealthy():
    nav = at_rest(started(3.0), 3.0 + GPS_TIMEOUT_S + 1.0, sensors=("compass", "depth", "dvl"))
    s = sent(vehicle(nav), "SYS_STATUS")
    assert s.onboard_control_sensors_present & GPS_BIT
    assert not s.onboard_control_sensors_health & GPS_BIT
    assert s.onboard_control_sensors_health & NAV_SENSORS == NAV_SENSORS


def test_sys_status_drops_the_depth_and_compass_bits_when_they_stop_and_the_imu_when_stale():
    nav = at_rest(started(3.0), 9.0, sensors=("dvl", "gps"))
    v = vehicle(nav)
    healthy = sent(v, "SYS_STATUS").onboard_control_sensors_health
    assert not healthy & M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    assert not healthy & M.MAV_SYS_STATUS_SENSOR_3D_MAG
    assert healthy & M.MAV_SYS_STATUS_SENSOR_3D_GYRO
    v.sim_t = nav.t + 1.0  # samples go on, the estimator has none of them
    assert (
        not sent(v, "SYS_STATUS").onboard_control_sensors_health & M.MAV_SYS_STATUS_SENSOR_3D_GYRO
    )


def test_sys_status_with_the_ideal_pose_claims_no_imu_pressure_or_gps():
    s = sent(vehicle(), "SYS_STATUS")
    assert not s.onboard_control_sensors_present & (NAV_SENSORS & ~M.MAV_SYS_STATUS_SENSOR_3D_MAG)
    assert not s.onboard_control_sensors_present & GPS_BIT
    assert s.onboard_control_sensors_health & (AHRS_BIT | PREARM_BIT) == AHRS_BIT | PREARM_BIT
    never = sent(vehicle(fix_at=None), "SYS_STATUS")
    assert not never.onboard_control_sensors_health & (AHRS_BIT | PREARM_BIT)


def test_sys_status_prearm_bit_follows_the_arming_checks():
    nav = started(3.0)
    v = vehicle(nav)
    assert sent(v, "SYS_STATUS").onboard_control_sensors_health & PREARM_BIT
    nav.position_sd_limit = 0.1  # the position SD over NAV_POS_ERR_MAX: arming refused
    assert v.commander.arming.problem() is not None
    assert not sent(v, "SYS_STATUS").onboard_control_sensors_health & PREARM_BIT
    v.commander.arming.mask = 0  # ARMING_CHECK 0: nothing checked
    assert sent(v, "SYS_STATUS").onboard_control_sensors_health & PREARM_BIT
