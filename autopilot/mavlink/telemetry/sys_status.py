"""SYS_STATUS: which sensors the vehicle has and whether they are healthy, the loop's load.

The simulated vehicle gives position and heading only, so no gyro or accelerometer is
claimed. The fix's sensors and the pre-arm check are healthy while fixes arrive, which is
what MAVSDK's ``is_armable`` waits for.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SYS_STATUS"
STREAM = Stream(MESSAGE, 1.0, 2.0)

SENSORS_OF_THE_FIX = (
    mavlink.MAV_SYS_STATUS_SENSOR_GPS  # the position fix
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG  # its heading
    | mavlink.MAV_SYS_STATUS_PREARM_CHECK  # arming needs a fresh fix
)
SENSORS_ALWAYS_HEALTHY = mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
SENSORS_PRESENT = SENSORS_OF_THE_FIX | SENSORS_ALWAYS_HEALTHY
NO_FENCE_BREACH = mavlink.MAV_SYS_STATUS_GEOFENCE
"""Healthy, never present: there is no fence, so none is breached (as ArduPilot reports it;
without the bit MAVProxy announces a 'fence breach' at every connect)."""


def build(v: Onboard) -> mavlink.MAVLink_sys_status_message:
    fix = SENSORS_OF_THE_FIX if v.failsafes.fix_fresh else 0
    healthy = SENSORS_ALWAYS_HEALTHY | NO_FENCE_BREACH | fix
    return mavlink.MAVLink_sys_status_message(
        SENSORS_PRESENT,
        SENSORS_PRESENT,
        healthy,
        v.load_permille,
        16000,
        -1,
        -1,
        0,
        v.link_errors,
        0,
        0,
        0,
        0,
    )
