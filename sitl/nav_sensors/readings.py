"""What the simulated sensors hand over, one record per message they become: the shared
readings (auvlink/nav_readings.py) with what their messages carry besides (an accuracy, the
DVL's altitude and figure of merit), each stamped ``t`` with its measurement time (s of
simulation time) and listed by ``NavSensors.sample`` at the sample it is delivered at."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame, UsblFix


@dataclass(slots=True, init=False)
class PressureReading:
    """The external pressure sensor (SCALED_PRESSURE2); its own ``__init__`` as the frequent
    readings' (auvlink/nav_readings.py)."""

    t: float
    pressure_hpa: float
    """Absolute, of the water above the sensor and the air above it."""
    temperature: float
    """degC."""

    def __init__(self, t: float, pressure_hpa: float, temperature: float) -> None:
        self.t = t
        self.pressure_hpa = pressure_hpa
        self.temperature = temperature


Shared = TypeVar("Shared", DvlReading, GpsFix, UsblFix)


@dataclass(slots=True)
class _Carrier(Generic[Shared]):
    """A shared reading (``reading``) with its message's other fields; stamped as it is.
    Generic, not a union narrowed in each carrier: mypyc compiles no attribute redefined
    with another type."""

    reading: Shared

    @property
    def t(self) -> float:
        return self.reading.t


@dataclass(slots=True)
class DvlPing(_Carrier[DvlReading]):
    """One DVL velocity report with bottom lock (VISION_POSITION_DELTA, DISTANCE_SENSOR)."""

    interval: float
    """s since the previous ping."""
    fom: float
    """m/s, the figure of merit (the velocity SD the DVL reports)."""
    altitude: float
    """m above the bottom."""
    min_altitude: float
    max_altitude: float


@dataclass(slots=True)
class GpsReading(_Carrier[GpsFix]):
    """A GPS fix (GPS_INPUT gps_id 0); ``accuracy`` its horizontal SD per axis, m."""

    accuracy: float
    satellites: int


@dataclass(slots=True)
class UsblReading(_Carrier[UsblFix]):
    """An acoustic fix (GPS_INPUT gps_id 1), delivered after the acoustic travel time;
    ``accuracy`` its SD per axis at this slant range, m."""

    accuracy: float


NavReading = ImuFrame | PressureReading | DvlPing | GpsReading | UsblReading
