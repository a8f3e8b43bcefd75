"""SCALED_PRESSURE2: the external depth sensor, as ArduSub reports it (its Bar30 is the second
barometer), from the depth the navigation fix measures and the sensor's model
(autopilot/core/depth_sensor.py). The simulated water has no temperature: a temperate sea's
constant.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SCALED_PRESSURE2"
STREAM = Stream(MESSAGE, 2.0)

WATER_TEMPERATURE_C = 15.0


def build(v: Onboard) -> mavlink.MAVLink_scaled_pressure2_message | None:
    fix = v.fix
    if fix is None or not math.isfinite(fix.z):
        return None
    return mavlink.MAVLink_scaled_pressure2_message(
        v.time_boot_ms,
        v.depth_sensor.pressure_hpa(fix.z),
        0.0,
        round(WATER_TEMPERATURE_C * 100),
        0,
    )
