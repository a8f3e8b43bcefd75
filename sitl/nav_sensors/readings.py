"""What the simulated sensors hand over, one record per message they become: each stamped with
its measurement time ``t`` (s of simulation time) and listed by ``NavSensors.sample`` at the
sample where it is delivered (after its latency)."""

from __future__ import annotations

from dataclasses import dataclass

Vector3 = tuple[float, float, float]


@dataclass(slots=True, frozen=True)
class ImuFrame:
    """The raw inertial frame of one sample (HIL_SENSOR)."""

    t: float
    accel: Vector3
    """m/s^2, body FRD, specific force (at rest z = -g)."""
    gyro: Vector3
    """rad/s, body FRD."""
    mag: Vector3 | None
    """gauss, body FRD; None when the compass has no fresh sample this time."""


@dataclass(slots=True, frozen=True)
class PressureReading:
    """The external pressure sensor (SCALED_PRESSURE2)."""

    t: float
    depth: float
    """m, as measured (noise and offset included); the message carries its pressure."""
    specific_gravity: float
    temperature: float
    """degC."""


@dataclass(slots=True, frozen=True)
class DvlPing:
    """One DVL velocity report with bottom lock (VISION_POSITION_DELTA and DISTANCE_SENSOR)."""

    t: float
    dt: float
    """s since the previous ping."""
    u: float
    v: float
    w: float
    """m/s, body FRD, over the bottom."""
    altitude: float
    """m above the bottom."""
    fom: float
    """m/s, the figure of merit (velocity SD the DVL reports)."""
    min_altitude: float
    max_altitude: float


@dataclass(slots=True, frozen=True)
class GpsReading:
    """A GPS fix (GPS_INPUT, gps_id 0), local NED metres."""

    t: float
    x: float
    y: float
    z: float
    hdop: float
    accuracy: float
    """m, horizontal (1 SD per axis)."""
    satellites: int


@dataclass(slots=True, frozen=True)
class UsblReading:
    """An acoustic fix (GPS_INPUT, gps_id 1), local NED metres, measured at ``t`` and delivered
    after the acoustic travel time."""

    t: float
    x: float
    y: float
    z: float
    slant_range: float
    """m, from the transceiver at the origin to the vehicle (true)."""
    accuracy: float
    """m, 1 SD per axis at this range."""


NavReading = ImuFrame | PressureReading | DvlPing | GpsReading | UsblReading
