"""The readings as the messages the simulator link carries (auvlink/mavlink/nav_sensors.py):
HIL_SENSOR, SCALED_PRESSURE2, VISION_POSITION_DELTA with DISTANCE_SENSOR, GPS_INPUT."""

from __future__ import annotations

from collections.abc import Callable

from auvlink.geo import GeoOrigin
from auvlink.mavlink import nav_sensors as codec
from auvlink.nav_readings import ImuFrame
from sitl.nav_sensors.readings import (
    DvlPing,
    GpsReading,
    NavReading,
    PressureReading,
    UsblReading,
)


class NavMessages:
    """Encodes each reading as its messages, the geodetic ones about ``origin``."""

    def __init__(self, origin: GeoOrigin) -> None:
        self.origin = origin
        self._encoders: dict[type, Callable[[NavReading], tuple]] = {
            ImuFrame: lambda r: (codec.encode_imu(r),),
            PressureReading: lambda r: (codec.encode_pressure(r.t, r.pressure_hpa, r.temperature),),
            DvlPing: self._dvl,
            GpsReading: lambda r: (codec.encode_gps(r.reading, origin, r.accuracy, r.satellites),),
            UsblReading: lambda r: (codec.encode_usbl(r.reading, origin, r.accuracy),),
        }

    def of(self, reading: NavReading) -> tuple:
        """The messages of one reading, in the order they are sent."""
        return self._encoders[type(reading)](reading)

    @staticmethod
    def _dvl(ping: DvlPing) -> tuple:
        """The ping's altitude, then its velocity: the driver's order."""
        return (
            codec.encode_altitude(ping.t, ping.altitude, ping.min_altitude, ping.max_altitude),
            codec.encode_dvl(ping.reading, ping.interval, ping.fom),
        )
