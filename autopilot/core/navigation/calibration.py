"""Sensor calibration: the raw IMU and compass frame corrected as ArduPilot corrects it.

The parameters are ArduPilot's, with its meaning and units, so QGroundControl's Sensors page
reads the vehicle as it reads ArduSub (its APMSensorsComponent checks COMPASS_DEV_ID*,
COMPASS_USE*, COMPASS_OFS*_* and INS_ACCOFFS_*):

- the compass's hard-iron offsets are ADDED to the raw field (AP_Compass ``correct_field``:
  field += offsets, mGauss), so COMPASS_OFS = -bias corrects a bias;
- the accelerometer's and the gyro's offsets are SUBTRACTED from the raw reading
  (AP_InertialSensor: accel -= INS_ACCOFFS, gyro -= INS_GYROFFS).

The heading is the corrected horizontal field's direction, psi = atan2(-m_y, m_x) (body FRD,
roll = pitch = 0, magnetic north taken as true north: no declination). The accelerometer
measures specific force, -g on z at rest; the estimator takes the acceleration, so g is added
back on z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from autopilot.core.parameters import ParamSpec, apply_defaults, declare
from auvlink.nav_readings import HeadingReading, ImuFrame, ImuSample

if TYPE_CHECKING:  # the vehicle file's types only (loading one is I/O: pyproject's no-io rule)
    from auvlink.vehicle import CalibrationSpec

Vector3 = tuple[float, float, float]

GRAVITY = 9.80665
"""Standard gravity (m/s^2): the specific force a level IMU at rest reads on z, negated."""
MILLIGAUSS_PER_GAUSS = 1000.0
SITL_COMPASS_DEV_ID = 97539
"""The device id ArduPilot's SITL gives its first compass (bus type SITL): a compass there."""
DEV_ID_MAX = 16777215
"""Device ids are 24-bit (bus type, bus, address, device type), exact in PARAM_VALUE's float."""
OFFSET_MAX_MGAUSS = 1800.0
"""Largest compass offset (mGauss): ArduPilot's COMPASS_OFFS_MAX default, beyond which its
pre-arm check calls the compass offsets too high (its documented -400..400 is advisory)."""
ACCEL_OFFSET_MAX = 3.5
"""Largest accelerometer offset (m/s^2): what ArduPilot's accelerometer calibration accepts."""
GYRO_OFFSET_MAX = 0.5
"""Largest gyro offset (rad/s, about 29 deg/s): ArduPilot gives INS_GYROFFS no range; a MEMS
gyro's bias is a few hundredths of this."""


@dataclass(slots=True)
class Offsets:
    """One sensor's offsets on the body axes (FRD)."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(slots=True)
class Compass:
    """One compass slot as ArduPilot's: device id (0: none there), use flag, offsets."""

    dev_id: int = 0
    use: int = 1
    offsets: Offsets = field(default_factory=Offsets)


def _offsets(
    prefix: str, units: str, what: str, bound: float, owner: str, stored: Vector3
) -> tuple[ParamSpec, ...]:
    return tuple(
        declare(f"{prefix}_{axis}", value, -bound, bound, units, f"{what}, body {axis}",
                field=f"{owner}.{axis.lower()}")
        for axis, value in zip("XYZ", stored, strict=True)
    )  # fmt: skip


SLOTS = ("first", "second", "third")
"""ArduPilot's three compass slots; their parameters' suffixes are "", "2" and "3"."""
NO_OFFSETS = (0.0, 0.0, 0.0)


def _compass(slot: str, dev_id: int, stored: Vector3) -> tuple[ParamSpec, ...]:
    index = SLOTS.index(slot)
    n = str(index + 1) if index else ""
    what = f"{slot} compass's"
    return (
        *_offsets(f"COMPASS_OFS{n}", "mGauss", f"{what} hard-iron offset added to the raw field",
                  OFFSET_MAX_MGAUSS, f"compasses.{slot}.offsets", stored),
        declare(f"COMPASS_DEV_ID{n}", dev_id, 0, DEV_ID_MAX, "",
                f"{what} device id (bus type, bus, address, type); 0: none there",
                field=f"compasses.{slot}.dev_id", integer=True, convert=int),
        declare(f"COMPASS_USE{n}", 1, 0, 1, "", f"{what} used for the heading: 0 no, 1 yes",
                field=f"compasses.{slot}.use", integer=True, convert=int),
    )  # fmt: skip


def calibration_parameters(stored: CalibrationSpec | None) -> tuple[ParamSpec, ...]:
    """The calibration's parameters, defaulting to the vehicle's stored calibration (zero
    offsets, never calibrated, without one)."""
    compass, accel, gyro = (
        (stored.compass_offsets, stored.accel_offsets, stored.gyro_offsets)
        if stored is not None
        else (NO_OFFSETS, NO_OFFSETS, NO_OFFSETS)
    )
    return (
        *_compass("first", SITL_COMPASS_DEV_ID, compass),
        *_compass("second", 0, NO_OFFSETS),
        *_compass("third", 0, NO_OFFSETS),
        *_offsets("INS_ACCOFFS", "m/s^2", "accelerometer offset subtracted from the reading",
                  ACCEL_OFFSET_MAX, "accel_offsets", accel),
        *_offsets("INS_GYROFFS", "rad/s", "gyro offset subtracted from the reading",
                  GYRO_OFFSET_MAX, "gyro_offsets", gyro),
    )  # fmt: skip


class SensorCalibration:
    """The calibration in force: the IMU's offsets and three compass slots, starting from the
    vehicle's stored calibration (``stored``; zero offsets when None).

    Only the first compass is fitted (its field comes in HIL_SENSOR); the second and third
    are declared with device id 0, because ArduPilot declares them and QGC reads them."""

    def __init__(self, stored: CalibrationSpec | None = None) -> None:
        self.accel_offsets = Offsets()
        self.gyro_offsets = Offsets()
        self.compasses = {slot: Compass() for slot in SLOTS}
        self._first = self.compasses["first"]
        """The compass whose field the frames carry (looked up once, read every sample)."""
        self._parameters = calibration_parameters(stored)
        apply_defaults(self)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return self._parameters

    @property
    def compass_used(self) -> bool:
        """The first compass is there (a device id) and used for the heading."""
        first = self._first
        return first.dev_id != 0 and first.use != 0

    def imu_sample(self, frame: ImuFrame) -> ImuSample:
        """Yaw rate and accelerations (gravity removed) from the raw frame, offsets taken off."""
        fx, fy, fz = frame.accel
        a = self.accel_offsets
        return ImuSample(
            frame.t, frame.gyro[2] - self.gyro_offsets.z, fx - a.x, fy - a.y, fz - a.z + GRAVITY
        )

    def heading(self, frame: ImuFrame) -> HeadingReading | None:
        """The compass heading of a frame whose field is fresh, offsets added; None without
        one (not fresh this sample, or no compass in use)."""
        mag = frame.mag
        if mag is None or not self.compass_used:
            return None
        ofs = self._first.offsets
        mx = mag[0] + ofs.x / MILLIGAUSS_PER_GAUSS
        my = mag[1] + ofs.y / MILLIGAUSS_PER_GAUSS
        return HeadingReading(frame.t, math.atan2(-my, mx))
