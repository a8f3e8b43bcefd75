"""Raw sensor readings of a vehicle at constant velocity and depth, as the simulator sends them.

The IMU frame carries specific force (z = -g at rest), body rates and, at the compass's rate,
the magnetic field in the body frame (plus a hard-iron bias, gauss); depth, DVL and USBL come
at their rates, the USBL fix delivered after its acoustic travel time. Every noise is the size
the Navigator's parameters declare, so its innovations must be consistent. Seeded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from autopilot.core.navigation import Navigator
from autopilot.core.navigation.calibration import GRAVITY
from autopilot.core.navigation.source import AidingReading, NavSource
from auvlink.nav_readings import DepthReading, DvlReading, ImuFrame, UsblFix

H = 0.01
SOUND_SPEED = 1500.0
FIELD_H = 0.25
"""Horizontal magnetic field, gauss (about Monterey's)."""
FIELD_Z = 0.4


@dataclass
class Stream:
    """Steps the truth; ``step`` gives the tick's aiding readings and its IMU frame."""

    seed: int = 1
    x: float = 40.0
    y: float = -25.0
    z: float = 30.0
    psi: float = 0.6
    vn: float = 0.2
    ve: float = 0.1
    mag_bias: tuple[float, float] = (0.0, 0.0)
    dvl_valid: bool = True
    k: int = 0
    delayed: list[tuple[float, UsblFix]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        self.nav = Navigator()
        """The default parameters: the noise of every sensor."""

    @property
    def t(self) -> float:
        return self.k * H

    def _n(self, sd: float) -> float:
        return float(self.rng.normal(0.0, sd))

    def step(self) -> tuple[list[AidingReading], ImuFrame]:
        self.k += 1
        t, nav, k = self.t, self.nav, self.k
        self.x += self.vn * H
        self.y += self.ve * H
        acc = nav.accel_noise / math.sqrt(H)
        mag = None
        if k % 2 == 0:
            sd = nav.compass_noise * FIELD_H  # across the field: heading noise NAV_MAG_NSE
            c, s = math.cos(self.psi), math.sin(self.psi)
            mag = (FIELD_H * c + self.mag_bias[0] + self._n(sd),
                   -FIELD_H * s + self.mag_bias[1] + self._n(sd), FIELD_Z)  # fmt: skip
        frame = ImuFrame(
            t,
            (self._n(acc), self._n(acc), -GRAVITY + self._n(acc)),
            (0.0, 0.0, self._n(nav.gyro_noise / math.sqrt(H))),
            mag,
        )
        readings: list[AidingReading] = []
        if k % 5 == 0:
            readings.append(DepthReading(t, self.z + self._n(nav.depth_noise)))
        if k % 20 == 3:
            c, s = math.cos(self.psi), math.sin(self.psi)
            sd = nav.dvl_noise
            readings.append(
                DvlReading(t, c * self.vn + s * self.ve + self._n(sd),
                           -s * self.vn + c * self.ve + self._n(sd), self._n(sd), self.dvl_valid)
            )  # fmt: skip
        if k % 100 == 50:
            rng = math.sqrt(self.x**2 + self.y**2 + self.z**2)
            sd = nav.usbl_noise + nav.usbl_range_noise * rng
            fix = UsblFix(t, self.x + self._n(sd), self.y + self._n(sd), self.z + self._n(sd), rng)
            self.delayed.append((t + 2.0 * rng / SOUND_SPEED, fix))
        while self.delayed and self.delayed[0][0] <= t + 1e-9:
            readings.append(self.delayed.pop(0)[1])
        return readings, frame


def feed(source: NavSource, readings: list[AidingReading], frame: ImuFrame):
    """One sample as the simulator link hands it on: the aiding readings first."""
    for reading in readings:
        source.take(reading)
    return source.sample(frame)


def fly(source: NavSource, stream: Stream, seconds: float) -> None:
    for _ in range(round(seconds / H)):
        feed(source, *stream.step())
