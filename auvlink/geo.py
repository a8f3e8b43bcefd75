"""Geodetic origin of the local NED frame, and the conversion between the two.

Missions may come in global frames (latitude, longitude, altitude) while the loops run in local
NED metres. Over the few kilometres a mission spans, a local tangent plane about the origin is
accurate to centimetres: north and east scale by the WGS-84 meridian and prime-vertical radii
of curvature at the origin's latitude, so the mapping is linear and its inverse exact. Altitude
is height above the sea surface, so it is the negative of the depth: alt = -z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)

# Monterey Bay, California, above the Monterey Submarine Canyon: deep water a few kilometres
# offshore, where MBARI has tested its AUVs for decades. Deep enough for the paper's spiral.
DEFAULT_LAT = 36.7
DEFAULT_LON = -122.1

MAX_ORIGIN_LATITUDE = 89.0


class LocalPoint(NamedTuple):
    """Local NED position: x north, y east, z down (m)."""

    x: float
    y: float
    z: float


class GeoPoint(NamedTuple):
    """Geodetic position: latitude and longitude (deg), altitude above the surface (m)."""

    lat: float
    lon: float
    alt: float


@dataclass(frozen=True)
class GeoOrigin:
    """Where local (0, 0, 0) is on the earth; the default is in Monterey Bay, at sea level.

    The poles are refused: east-west metres per degree vanish there and the plane degenerates.
    """

    lat: float = DEFAULT_LAT
    lon: float = DEFAULT_LON

    def __post_init__(self) -> None:
        if not math.isfinite(self.lat) or abs(self.lat) > MAX_ORIGIN_LATITUDE:
            raise ValueError(
                f"origin latitude must be within +-{MAX_ORIGIN_LATITUDE:g} deg, got {self.lat!r}"
            )
        if not math.isfinite(self.lon) or abs(self.lon) > 180.0:
            raise ValueError(f"origin longitude must be within +-180 deg, got {self.lon!r}")

    @property
    def metres_per_radian(self) -> tuple[float, float]:
        """(north, east) metres per radian of latitude and of longitude at the origin."""
        phi = math.radians(self.lat)
        w = 1.0 - WGS84_E2 * math.sin(phi) ** 2
        meridian = WGS84_A * (1.0 - WGS84_E2) / w**1.5
        prime_vertical = WGS84_A / math.sqrt(w)
        return meridian, prime_vertical * math.cos(phi)

    def to_local(self, lat: float, lon: float, alt: float = 0.0) -> LocalPoint:
        """NED metres of a geodetic point; longitude differences wrap across +-180 deg."""
        north, east = self.metres_per_radian
        dlon = _wrap_degrees(lon - self.lon)
        return LocalPoint(
            math.radians(lat - self.lat) * north,
            math.radians(dlon) * east,
            -alt,
        )

    def to_geodetic(self, x: float, y: float, z: float = 0.0) -> GeoPoint:
        """Latitude, longitude and altitude of a local NED point (the exact inverse)."""
        north, east = self.metres_per_radian
        return GeoPoint(
            self.lat + math.degrees(x / north),
            _wrap_degrees(self.lon + math.degrees(y / east)),
            -z,
        )


def parse_origin(text: str) -> GeoOrigin:
    """A GeoOrigin from "LAT,LON" in degrees (the ``--origin`` flag); ValueError names why."""
    parts = text.split(",")
    if len(parts) != 2:
        raise ValueError(f"origin must be LAT,LON in degrees, got {text!r}")
    try:
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"origin must be two numbers LAT,LON in degrees, got {text!r}") from None
    return GeoOrigin(lat, lon)


def wrap_angle(a: float) -> float:
    """Wrap an angle in radians to (-pi, pi], the range of every heading in the project."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def _wrap_degrees(a: float) -> float:
    """Wrap an angle in degrees to (-180, 180]."""
    a = math.fmod(a + 180.0, 360.0)
    if a <= 0.0:
        a += 360.0
    return a - 180.0
