"""What the simulated sensors hand over, one record per message they become: the shared
readings (auvlink/nav_readings.py) with what their messages carry besides (an accuracy, the
DVL's altitude and figure of merit), each stamped ``t`` with its measurement time (s of
simulation time) and listed by ``NavSensors.sample`` at the sample it is delivered at."""

from __future__ import annotations

from dataclasses import dataclass

from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame, UsblFix


@dataclass(slots=True)
class PressureReading:
    """The external pressure sensor (SCALED_PRESSURE2)."""

    t: float
    pressure_hpa: float
    """Absolute, of the water above the sensor and the air above it."""
    temperature: float
    """degC."""


class _Carrier:
    """A shared reading (``reading``) with its message's other fields; stamped as it is."""

    __slots__ = ()
    reading: DvlReading | GpsFix | UsblFix

    @property
    def t(self) -> float:
        return self.reading.t


@dataclass(slots=True)
class DvlPing(_Carrier):
    """One DVL velocity report with bottom lock (VISION_POSITION_DELTA, DISTANCE_SENSOR)."""

    reading: DvlReading
    interval: float
    """s since the previous ping."""
    fom: float
    """m/s, the figure of merit (the velocity SD the DVL reports)."""
    altitude: float
    """m above the bottom."""
    min_altitude: float
    max_altitude: float


@dataclass(slots=True)
class GpsReading(_Carrier):
    """A GPS fix (GPS_INPUT gps_id 0); ``accuracy`` its horizontal SD per axis, m."""

    reading: GpsFix
    accuracy: float
    satellites: int


@dataclass(slots=True)
class UsblReading(_Carrier):
    """An acoustic fix (GPS_INPUT gps_id 1), delivered after the acoustic travel time;
    ``accuracy`` its SD per axis at this slant range, m."""

    reading: UsblFix
    accuracy: float


NavReading = ImuFrame | PressureReading | DvlPing | GpsReading | UsblReading
