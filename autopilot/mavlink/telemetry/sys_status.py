"""SYS_STATUS: which sensors the vehicle has and whether they are healthy, the loop's load
(median compute time over the control period, permille), the battery's newest reading, and in
errors_comm the datagrams that did not parse on both links.

The simulated vehicle gives position and heading only, so no gyro or accelerometer is
claimed. Its position is the simulator's navigation fix, not a GPS: the GPS bit is present
and healthy only when a GPS receiver is (``gps_raw_int.has_gps``), as ArduSub sets it from
``gps.status() > NO_GPS``. The heading sensor and the pre-arm check are healthy while fixes
arrive, which is what MAVSDK's ``is_armable`` waits for. A vehicle with a monitored battery
(BATT_MONITOR not 0) has the battery sensor, healthy as in ArduPilot while readings come and no
battery failsafe has tripped (nor the battery says it failed); voltage, current and charge left
are its newest reading's, and UINT16_MAX, -1, -1 (not known) without one. The leak detector and
the internal barometer have no bits, as in ArduSub (GCS_Sub::update_vehicle_sensor_status_flags
gives ABSOLUTE_PRESSURE to the depth sensor and reports no leak).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe import BatteryLevel
from autopilot.mavlink.streams import Stream
from autopilot.mavlink.telemetry.battery_status import BATTERY_SAYS_WORSE
from autopilot.mavlink.telemetry.gps_raw_int import has_gps
from auvlink.mavlink.simlink import BATTERY_STALE_S

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SYS_STATUS"
STREAM = Stream(MESSAGE, 1.0, 2.0)

SENSORS_OF_THE_FIX = (
    mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG  # its heading
    | mavlink.MAV_SYS_STATUS_PREARM_CHECK  # arming needs a fresh fix
)
GPS = mavlink.MAV_SYS_STATUS_SENSOR_GPS
SENSORS_ALWAYS_HEALTHY = mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
SENSORS_PRESENT = SENSORS_OF_THE_FIX | SENSORS_ALWAYS_HEALTHY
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


def build(v: Onboard) -> mavlink.MAVLink_sys_status_message:
    fix = SENSORS_OF_THE_FIX if v.failsafes.fix_fresh else 0
    healthy = SENSORS_ALWAYS_HEALTHY | NO_FENCE_BREACH | fix
    present = SENSORS_PRESENT
    if has_gps(v):
        present |= GPS
        healthy |= GPS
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
