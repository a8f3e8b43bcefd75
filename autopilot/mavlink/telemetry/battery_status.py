"""BATTERY_STATUS: the battery's newest reading, as the vehicle reports it to ground stations.

The smart battery's figures as they came (auvlink/mavlink/battery_status.py encodes them); the
charge state is the battery failsafe's, as ArduPilot's: OK, LOW or CRITICAL, unless the
battery itself says it failed or is unhealthy. None until a reading came (and always for a
vehicle without a battery, or with BATT_MONITOR 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe import BatteryLevel
from autopilot.mavlink.streams import Stream
from auvlink.mavlink.battery_status import encode

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "BATTERY_STATUS"
STREAM = Stream(MESSAGE, 1.0, 2.0)

CHARGE_STATE = {
    BatteryLevel.NONE: mavlink.MAV_BATTERY_CHARGE_STATE_OK,
    BatteryLevel.LOW: mavlink.MAV_BATTERY_CHARGE_STATE_LOW,
    BatteryLevel.CRITICAL: mavlink.MAV_BATTERY_CHARGE_STATE_CRITICAL,
}
BATTERY_SAYS_WORSE = (mavlink.MAV_BATTERY_CHARGE_STATE_FAILED,
                      mavlink.MAV_BATTERY_CHARGE_STATE_UNHEALTHY)  # fmt: skip


def charge_state(v: Onboard) -> int:
    reading = v.battery
    if reading is not None and reading.charge_state in BATTERY_SAYS_WORSE:
        return reading.charge_state
    return CHARGE_STATE[v.failsafes.battery.level]


def build(v: Onboard) -> mavlink.MAVLink_battery_status_message | None:
    if v.battery is None or not v.failsafes.battery.enabled:
        return None
    return encode(v.battery, charge_state(v))
