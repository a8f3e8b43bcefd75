"""The sensor faults in force, as the scenario's events compose them (sitl/events.py) and the
sensor models read them at each sample."""

from __future__ import annotations

from dataclasses import dataclass

Vector3 = tuple[float, float, float]
ZERO3: Vector3 = (0.0, 0.0, 0.0)


@dataclass(slots=True)
class NavFaults:
    """What is wrong with the navigation sensors now (all clear by default)."""

    aiding_lost: bool = False
    """A navigation dropout: pressure, DVL, GPS and USBL are silent; the IMU and compass
    (HIL_SENSOR) keep coming."""
    dvl_lock_lost: bool = False
    gps_lost: bool = False
    usbl_lost: bool = False
    usbl_outlier_probability: float | None = None
    """Replaces the USBL's own outlier probability while set."""
    usbl_outlier_size: float | None = None
    compass_bias: Vector3 = ZERO3
    """mGauss, body FRD, added to the hard-iron bias."""
    gyro_drift: Vector3 = ZERO3
    """rad/s added to the gyro's bias now."""
    accel_drift: Vector3 = ZERO3
    """m/s^2 added to the accelerometer's bias now."""
