"""The electronics enclosure: its air's pressure and temperature, and its leak detector.

The enclosure is sealed at ``SEALED_PRESSURE_PA`` and ``AMBIENT_C``; heat from a scenario's
``enclosure-overheat`` raises the temperature, and the sealed air's pressure follows it at
constant volume (Gay-Lussac: p = p0 T / T0), so an overheated enclosure also reads high on the
internal barometer, as a real one does. A ``leak`` event wets the detector's probe.
"""

from __future__ import annotations

SEALED_PRESSURE_PA = 101_325.0
"""Absolute pressure the enclosure was sealed at (one atmosphere, at the surface)."""
AMBIENT_C = 25.0
"""Temperature of the enclosure's air without extra heat."""
KELVIN = 273.15


class Enclosure:
    """The enclosure's state: extra heat (degC over ambient) and whether the probe is wet."""

    def __init__(self) -> None:
        self.heat = 0.0
        self.wet = False

    @property
    def temperature_c(self) -> float:
        return AMBIENT_C + self.heat

    @property
    def pressure_pa(self) -> float:
        return SEALED_PRESSURE_PA * (self.temperature_c + KELVIN) / (AMBIENT_C + KELVIN)
