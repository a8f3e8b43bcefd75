"""A synthetic 4-DOF run for the navigation tests: a kinematic truth and its sensors, seeded.

The truth moves with piecewise-constant earth-frame accelerations and yaw rate over each 10 ms
tick, the discretisation the filter assumes; its gyro bias, compass offset and heave
accelerometer bias random-walk, and every sensor adds white noise, each of the size the
filter's parameters declare: on such a run the filter's model is right, so its innovations
must be consistent with their covariances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from autopilot.core.navigation import Navigator
from auvlink import nav_readings as sensors
from auvlink.geo import wrap_angle

H = 0.01
SOUND_SPEED = 1500.0
CALIBRATED = {"heading": 0.005, "compass_offset": 0.005}
"""The run starts at a heading known to 5 mrad, with the compass's offset calibrated as well."""


@dataclass
class Truth:
    t: float = 0.0
    x: float = 120.0
    y: float = -80.0
    z: float = 30.0
    psi: float = 0.3
    vn: float = 0.0
    ve: float = 0.0
    w: float = 0.0
    gyro_bias: float = 0.0
    compass_offset: float = 0.0
    accel_bias: float = 0.0


@dataclass
class Run:
    """Steps the truth and feeds the navigator the sensors due at each tick."""

    seed: int = 1
    nav: Navigator = field(default_factory=Navigator)
    truth: Truth = field(default_factory=Truth)
    dvl_valid: bool = True
    usbl_period: float = 1.0
    usbl_delayed: bool = True
    k: int = 0
    initial_sd: dict[str, float] = field(default_factory=lambda: dict(CALIBRATED))

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        tr = self.truth
        self.nav.reset(tr.t, tr.x, tr.y, tr.z, tr.psi, self.initial_sd)
        self.pending: list[tuple[float, sensors.UsblFix]] = []

    def _noise(self, sd: float) -> float:
        return float(self.rng.normal(0.0, sd))

    def step(self) -> None:
        tr, nav = self.truth, self.nav
        t0 = tr.t
        an = 0.03 * math.cos(0.05 * t0)
        ae = 0.03 * math.sin(0.031 * t0)
        az = 0.01 * math.cos(0.04 * t0)
        r = 0.04 * math.sin(0.02 * t0)
        c, s = math.cos(tr.psi), math.sin(tr.psi)
        ax, ay = c * an + s * ae, -s * an + c * ae
        tr.x += tr.vn * H + 0.5 * an * H * H
        tr.y += tr.ve * H + 0.5 * ae * H * H
        tr.z += tr.w * H + 0.5 * az * H * H
        tr.vn += an * H
        tr.ve += ae * H
        tr.w += az * H
        tr.psi = wrap_angle(tr.psi + r * H)
        root_h = math.sqrt(H)
        tr.gyro_bias += self._noise(nav.gyro_bias_walk * root_h)
        tr.compass_offset += self._noise(nav.compass_offset_walk * root_h)
        tr.accel_bias += self._noise(nav.accel_bias_walk * root_h)
        self.k += 1
        tr.t = t = self.k * H
        acc_sd = nav.accel_noise / math.sqrt(H)
        nav.predict(
            sensors.ImuSample(
                t,
                r + tr.gyro_bias + self._noise(nav.gyro_noise / math.sqrt(H)),
                ax + self._noise(acc_sd),
                ay + self._noise(acc_sd),
                az + tr.accel_bias + self._noise(acc_sd),
            )
        )
        k = self.k
        if k % 10 == 0:
            nav.fuse_compass(
                sensors.HeadingReading(
                    t, wrap_angle(tr.psi + tr.compass_offset + self._noise(nav.compass_noise))
                )
            )
        if k % 20 == 5:
            nav.fuse_depth(sensors.DepthReading(t, tr.z + self._noise(nav.depth_noise)))
        if k % 16 == 3:
            c, s = math.cos(tr.psi), math.sin(tr.psi)
            sd = nav.dvl_noise
            nav.fuse_dvl(
                sensors.DvlReading(
                    t,
                    c * tr.vn + s * tr.ve + self._noise(sd),
                    -s * tr.vn + c * tr.ve + self._noise(sd),
                    tr.w + self._noise(sd),
                    self.dvl_valid,
                )
            )
        if k % round(self.usbl_period / H) == 0:
            rng = math.sqrt(tr.x**2 + tr.y**2 + tr.z**2)
            sd = nav.usbl_noise + nav.usbl_range_noise * rng
            fix = sensors.UsblFix(
                t, tr.x + self._noise(sd), tr.y + self._noise(sd), tr.z + self._noise(sd), rng
            )
            arrival = t + (2.0 * rng / SOUND_SPEED if self.usbl_delayed else 0.0)
            self.pending.append((arrival, fix))
        while self.pending and self.pending[0][0] <= t + 1e-9:
            nav.fuse_usbl(self.pending.pop(0)[1])

    def fly(self, seconds: float) -> None:
        for _ in range(round(seconds / H)):
            self.step()
