"""The navigation sensors' readings, each stamped with its measurement time t (s).

The simulator's sensors make them, the simulator link carries them
(auvlink/mavlink/nav_sensors.py) and the autopilot's estimator takes them. Local NED (x north,
y east, z down, m), heading psi from north (rad), body axes u forward, v right, w down; 4 DOF
(roll = pitch = 0). A field a sensor did not measure is NaN, and such a reading is refused.

Slotted, not frozen: an IMU frame and its calibrated sample are built a hundred times a second
on both ends of the link, and a frozen dataclass costs three to four times as much to build.
Nothing changes a reading after it is made. The readings made every sample or nearly (the IMU
frame and sample, the compass heading, the depth) write their own ``__init__``: compiled
(kernels/compiled.py), the one ``dataclasses`` generates stays a Python function called with
an argument tuple, about 0.5 us a reading; their own is built natively. Interpreted, the two
run the same bytecode.
"""

from __future__ import annotations

from dataclasses import dataclass

Vector3 = tuple[float, float, float]


@dataclass(slots=True, init=False)
class ImuFrame:
    """One raw IMU sample as the sensor gives it, before calibration: the specific force
    (m/s^2, body FRD; at rest z = -g), the angular rate (rad/s, body FRD) and, when the
    compass measured at this sample, the magnetic field (gauss, body FRD), else None."""

    t: float
    accel: Vector3
    gyro: Vector3
    mag: Vector3 | None

    def __init__(self, t: float, accel: Vector3, gyro: Vector3, mag: Vector3 | None = None) -> None:
        self.t = t
        self.accel = accel
        self.gyro = gyro
        self.mag = mag


@dataclass(slots=True, init=False)
class ImuSample:
    """Yaw rate r (rad/s) and the body-frame accelerations (m/s^2, gravity removed), each the
    mean over the interval that ends at t, as a delta-angle / delta-velocity IMU gives them."""

    t: float
    r: float
    ax: float
    ay: float
    az: float

    def __init__(self, t: float, r: float, ax: float, ay: float, az: float) -> None:
        self.t = t
        self.r = r
        self.ax = ax
        self.ay = ay
        self.az = az


@dataclass(slots=True, init=False)
class HeadingReading:
    """Compass / AHRS heading (rad): the true heading plus a slowly varying hard-iron offset."""

    t: float
    psi: float

    def __init__(self, t: float, psi: float) -> None:
        self.t = t
        self.psi = psi


@dataclass(slots=True, init=False)
class DepthReading:
    """Pressure depth z (m, positive down)."""

    t: float
    z: float

    def __init__(self, t: float, z: float) -> None:
        self.t = t
        self.z = z


@dataclass(slots=True)
class DvlReading:
    """Body-frame velocity over the bottom (m/s); ``valid`` is False without bottom lock (above
    the DVL's range or below its minimum altitude)."""

    t: float
    u: float
    v: float
    w: float
    valid: bool = True


@dataclass(slots=True)
class GpsFix:
    """Horizontal position (m, local NED), near the surface only."""

    t: float
    x: float
    y: float


@dataclass(slots=True)
class UsblFix:
    """Acoustic position fix (m, local NED) measured at ``t`` and delivered later, after the
    acoustic travel time; ``slant_range`` (m) is the transceiver's range to the vehicle, which
    the fix's noise grows with."""

    t: float
    x: float
    y: float
    z: float
    slant_range: float
