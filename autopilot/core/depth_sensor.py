"""The external depth sensor's model: the pressure it reads at a depth, for the water it is in.

press_abs (hPa) = surface pressure + rho g depth / 100, with rho g = 9800 Pa/m times
BARO_SPEC_GRAV: AP_Baro turns a water sensor's pressure into depth by
``(ground_pressure - pressure) / 9800 / BARO_SPEC_GRAV``, so ArduSub's arithmetic, and a
script's that copies it, gets this vehicle's depth back. Above the surface the sensor reads
the air's pressure. SCALED_PRESSURE2 (autopilot/mavlink/telemetry) reports it.
"""

from __future__ import annotations

from autopilot.core.parameters import ParamSpec, apply_defaults, declare

SURFACE_PRESSURE_HPA = 1013.25
"""Air pressure at the surface: the standard atmosphere's 101325 Pa (AP_Baro's sea level)."""
PASCAL_PER_METRE = 9800.0
"""AP_Baro's rho g for a water sensor of specific gravity 1."""

PARAMETERS = (
    declare(
        "BARO_SPEC_GRAV", 1.0, 0.9, 1.1, "",
        "specific gravity of the water for the depth sensor: 1.0 fresh, 1.024 salt",
        field="specific_gravity",
    ),
)  # fmt: skip


class DepthSensor:
    """The depth sensor's setting: the water's specific gravity (AP_Baro's BARO_SPEC_GRAV)."""

    specific_gravity: float

    def __init__(self) -> None:
        apply_defaults(self)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def pressure_hpa(self, depth: float) -> float:
        """Absolute pressure at ``depth`` m (positive down), hPa."""
        water = PASCAL_PER_METRE * self.specific_gravity * max(0.0, depth)
        return SURFACE_PRESSURE_HPA + water / 100.0

    def depth_m(self, pressure_hpa: float) -> float:
        """Depth (m, positive down) of an absolute pressure (hPa), as AP_Baro computes it;
        negative above the surface's pressure, NaN for a NaN pressure."""
        return (
            (pressure_hpa - SURFACE_PRESSURE_HPA)
            * 100.0
            / (PASCAL_PER_METRE * self.specific_gravity)
        )
