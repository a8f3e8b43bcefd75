"""SCALED_PRESSURE2: the external depth sensor, as ArduSub reports it (its Bar30 is the second
barometer), from the depth the navigation fix measures.

press_abs (hPa) = surface pressure + rho g depth / 100, with rho g = 9800 Pa/m times
BARO_SPEC_GRAV: AP_Baro turns a water sensor's pressure into depth by
``(ground_pressure - pressure) / 9800 / BARO_SPEC_GRAV``, so ArduSub's arithmetic, and a
script's that copies it, gets this vehicle's depth back. Above the surface the sensor reads
the air's pressure. The simulated water has no temperature: a temperate sea's constant.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.parameters import ParamSpec, declare
from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SCALED_PRESSURE2"
STREAM = Stream(MESSAGE, 2.0)

SURFACE_PRESSURE_HPA = 1013.25
"""Air pressure at the surface: the standard atmosphere's 101325 Pa (AP_Baro's sea level)."""
PASCAL_PER_METRE = 9800.0
"""AP_Baro's rho g for a water sensor of specific gravity 1."""
WATER_TEMPERATURE_C = 15.0

PARAMETERS = (
    declare(
        "BARO_SPEC_GRAV", 1.0, 0.9, 1.1, "",
        "specific gravity of the water for the depth sensor: 1.0 fresh, 1.024 salt",
        field="specific_gravity",
    ),
)  # fmt: skip


class DepthSensor:
    """The depth sensor's setting: the water's specific gravity (AP_Baro's BARO_SPEC_GRAV)."""

    def __init__(self) -> None:
        self.specific_gravity = PARAMETERS[0].default

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def pressure_hpa(self, depth: float) -> float:
        """Absolute pressure at ``depth`` m (positive down), hPa."""
        water = PASCAL_PER_METRE * self.specific_gravity * max(0.0, depth)
        return SURFACE_PRESSURE_HPA + water / 100.0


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
