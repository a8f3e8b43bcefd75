"""SYS_STATUS: which sensors the vehicle has and whether they are healthy, the loop's load
(median compute time over the control period, permille), the battery's newest reading, and in
errors_comm the datagrams that did not parse on both links.

The sensor bits are ArduPilot's (GCS_MAVLINK::update_sensor_status_flags with ArduSub's
GCS_Sub::update_vehicle_sensor_status_flags) for the sensors the vehicle really has. With the
navigation sensors (the estimator in the loop): the 3D gyro and accelerometer (the IMU, healthy
while its samples reach the estimator), the 3D magnetometer (healthy while the compass is fused,
its test ratio under 1), the absolute pressure sensor (ArduSub gives the bit to the depth
sensor: healthy while depths are fused), the GPS (present once its receiver spoke, as ArduSub's
``gps.status() > NO_GPS``, healthy with a 3D fix) and the AHRS (healthy while the attitude and
the horizontal position are good: EKF_STATUS_REPORT's flags). With the ideal pose (``sitl --nav
ideal``) the position and heading are the simulator's navigation fix: the magnetometer bit
stands for its heading and the AHRS for the fix, both healthy while fixes arrive, and no IMU,
pressure sensor or GPS is claimed. The pre-arm check is healthy while the checks ARMING_CHECK
enables would let the vehicle arm, and while armed (AP_Arming_Sub passes them then), which is
what MAVSDK's ``is_armable`` waits for. A vehicle
with a monitored battery (BATT_MONITOR not 0) has the battery sensor, healthy as in ArduPilot
while readings come and no battery failsafe has tripped (nor the battery says it failed);
voltage, current and charge left are its newest reading's, and UINT16_MAX, -1, -1 (not known)
without one. The leak detector and the internal barometer have no bits, as in ArduSub
(GCS_Sub::update_vehicle_sensor_status_flags reports no leak).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe import BatteryLevel
from autopilot.core.navigation.estimator import COMPASS
from autopilot.core.navigation.history import DEPTH
from autopilot.mavlink.streams import Stream
from autopilot.mavlink.telemetry.battery_status import BATTERY_SAYS_WORSE
from autopilot.mavlink.telemetry.ekf_status_report import HEIGHT_TIMEOUT_S, filter_healthy
from autopilot.mavlink.telemetry.gps_raw_int import gps_fix_type
from auvlink.mavlink.simlink import BATTERY_STALE_S

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SYS_STATUS"
STREAM = Stream(MESSAGE, 1.0, 2.0)

GYRO = mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
ACCEL = mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
MAG = mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
PRESSURE = mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
GPS = mavlink.MAV_SYS_STATUS_SENSOR_GPS
AHRS = mavlink.MAV_SYS_STATUS_AHRS
PREARM = mavlink.MAV_SYS_STATUS_PREARM_CHECK
SENSORS_ALWAYS_HEALTHY = mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
SENSORS_PRESENT = PREARM | AHRS | SENSORS_ALWAYS_HEALTHY
IMU_STALE_S = 0.5
"""The IMU is unhealthy once the estimator's newest sample is this much older than the
vehicle's time (its samples refused, or stopped)."""
COMPASS_STALE_S = 1.0
"""The compass is unhealthy once its newest fused heading is this old."""
NO_FENCE_BREACH = mavlink.MAV_SYS_STATUS_GEOFENCE
"""Healthy, never present: there is no fence, so none is breached (as ArduPilot reports it;
without the bit MAVProxy announces a 'fence breach' at every connect)."""
BATTERY = mavlink.MAV_SYS_STATUS_SENSOR_BATTERY
UNKNOWN_VOLTAGE = 0xFFFF


def battery_healthy(v: Onboard) -> bool:
    r = v.battery
    return (
        r is not None
        and v.sim_t - r.t <= BATTERY_STALE_S
        and v.failsafes.battery.level is BatteryLevel.NONE
        and r.charge_state not in BATTERY_SAYS_WORSE
    )


def battery_fields(v: Onboard) -> tuple[int, int, int]:
    """voltage_battery (mV), current_battery (cA), battery_remaining (%); unknown if none."""
    r = v.battery
    if r is None or not v.failsafes.battery.enabled:
        return UNKNOWN_VOLTAGE, -1, -1
    mv = round(r.voltage * 1000.0) if math.isfinite(r.voltage) else UNKNOWN_VOLTAGE
    ca = round(r.current * 100.0) if math.isfinite(r.current) else -1
    return min(mv, UNKNOWN_VOLTAGE), max(-1, min(ca, 32767)), r.remaining


def navigation_sensors(v: Onboard) -> tuple[int, int]:
    """The navigation sensors' bits: (present, healthy)."""
    nav = v.navigator
    if nav is None:
        return MAG, MAG if v.failsafes.fix_fresh else 0
    present = GYRO | ACCEL | MAG | PRESSURE
    healthy = GYRO | ACCEL if v.sim_t - nav.t <= IMU_STALE_S else 0
    compass = nav.stats[COMPASS]
    if nav.t - compass.last_t <= COMPASS_STALE_S and compass.test_ratio < 1.0:
        healthy |= MAG
    if nav.t - nav.stats[DEPTH].last_t <= HEIGHT_TIMEOUT_S:
        healthy |= PRESSURE
    fix = gps_fix_type(v)
    if fix > mavlink.GPS_FIX_TYPE_NO_GPS:
        present |= GPS
        healthy |= GPS if fix >= mavlink.GPS_FIX_TYPE_3D_FIX else 0
    return present, healthy


def build(v: Onboard) -> mavlink.MAVLink_sys_status_message:
    sensors, healthy = navigation_sensors(v)
    present = SENSORS_PRESENT | sensors
    healthy |= SENSORS_ALWAYS_HEALTHY | NO_FENCE_BREACH
    if filter_healthy(v):
        healthy |= AHRS
    if v.commander.armed or v.commander.arming.problem() is None:
        healthy |= PREARM
    if v.vehicle.battery is not None and v.failsafes.battery.enabled:
        present |= BATTERY
        healthy |= BATTERY if battery_healthy(v) else 0
    return mavlink.MAVLink_sys_status_message(
        present,
        present,
        healthy,
        v.load_permille,
        *battery_fields(v),
        0,
        v.link_errors,
        0,
        0,
        0,
        0,
    )
