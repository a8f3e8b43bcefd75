"""The inertial unit: body-frame specific force and angular rate with white noise, a turn-on
bias, a bias random walk and a scenario's bias drift (ImuSpec in auvlink/vehicle.py)."""

from __future__ import annotations

import math
import random

from auvlink.vehicle import ImuSpec
from sitl.nav_sensors.faults import NavFaults, Vector3
from sitl.nav_sensors.normal import StandardNormal


class Imu:
    """Sampled once per simulator sample of ``period`` s: a noise density n per root hertz is a
    per-sample SD n / sqrt(period), a random walk of q per root second a per-sample step of
    q * sqrt(period) (the discrete forms of the estimator's continuous models)."""

    def __init__(self, spec: ImuSpec, period: float, rng: random.Random) -> None:
        root = math.sqrt(period)
        self._gyro_sd = spec.gyro_noise / root
        self._accel_sd = spec.accel_noise / root
        self._gyro_step = spec.gyro_bias_walk * root
        self._accel_step = spec.accel_bias_walk * root
        self.gyro_bias = list(spec.gyro_bias)
        """rad/s, body FRD: the bias now (turn-on bias plus its walk so far)."""
        self.accel_bias = list(spec.accel_bias)
        """m/s^2, body FRD."""
        self._normal = StandardNormal(rng)

    def measure(self, r: float, accel: Vector3, faults: NavFaults) -> tuple[Vector3, Vector3]:
        """(specific force, angular rate) read for yaw rate ``r`` (rad/s) and the true specific
        force ``accel`` (m/s^2, body FRD); the biases walk one step after."""
        n = self._normal
        gb, ab = self.gyro_bias, self.accel_bias
        gd, ad = faults.gyro_drift, faults.accel_drift
        sg, sa = self._gyro_sd, self._accel_sd
        gyro = (
            gb[0] + gd[0] + sg * n(),
            gb[1] + gd[1] + sg * n(),
            r + gb[2] + gd[2] + sg * n(),
        )
        force = (
            accel[0] + ab[0] + ad[0] + sa * n(),
            accel[1] + ab[1] + ad[1] + sa * n(),
            accel[2] + ab[2] + ad[2] + sa * n(),
        )
        if self._gyro_step:
            step = self._gyro_step
            gb[0] += step * n()
            gb[1] += step * n()
            gb[2] += step * n()
        if self._accel_step:
            step = self._accel_step
            ab[0] += step * n()
            ab[1] += step * n()
            ab[2] += step * n()
        return force, gyro
