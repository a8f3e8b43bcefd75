"""The inertial unit: body-frame specific force and angular rate with white noise, a turn-on
bias, a bias random walk and a scenario's bias drift (ImuSpec in auvlink/vehicle.py)."""

from __future__ import annotations

import math
import random

import numpy as np

from auvlink.vehicle import ImuSpec
from sitl.nav_sensors.faults import NavFaults, Vector3
from sitl.nav_sensors.normal import NormalRows

NOISE_DRAWS = 6
"""Draws of a sample's white noise: gyro x, y, z, then accelerometer x, y, z; a walking bias
draws three more per sensor after them (gyro's first)."""


class Imu:
    """Sampled once per simulator sample of ``period`` s: a noise density n per root hertz is a
    per-sample SD n / sqrt(period), a random walk of q per root second a per-sample step of
    q * sqrt(period) (the discrete forms of the estimator's continuous models)."""

    def __init__(self, spec: ImuSpec, period: float, rng: random.Random) -> None:
        root = math.sqrt(period)
        gyro_sd, accel_sd = spec.gyro_noise / root, spec.accel_noise / root
        self._scale = np.array((gyro_sd,) * 3 + (accel_sd,) * 3)
        self._walks = [
            (axis, step)
            for axis, step in ((0, spec.gyro_bias_walk * root), (3, spec.accel_bias_walk * root))
            if step
        ]
        """(first bias column, per-sample step) of each walking bias, in draw order."""
        self._bias = np.array((*spec.gyro_bias, *spec.accel_bias), dtype=float)
        """Gyro then accelerometer bias at the start of the next block of draws."""
        self._noise = NormalRows(rng, NOISE_DRAWS + 3 * len(self._walks), self._block)

    @property
    def gyro_bias(self) -> list[float]:
        """rad/s, body FRD: the bias now (turn-on bias plus its walk so far)."""
        return self._noise.peek()[0:3]

    @property
    def accel_bias(self) -> list[float]:
        """m/s^2, body FRD."""
        return self._noise.peek()[3:6]

    def _block(self, draws: np.ndarray) -> list[list[float]]:
        """Per sample: the six biases it reads (before its walk step), then its six noise terms."""
        n = len(draws)
        bias = np.zeros((n + 1, 6))
        bias[0] = self._bias
        for k, (axis, step) in enumerate(self._walks):
            first = NOISE_DRAWS + 3 * k
            bias[1:, axis : axis + 3] = step * draws[:, first : first + 3]
        np.cumsum(bias, axis=0, out=bias)
        self._bias = bias[n].copy()
        return np.hstack((bias[:n], draws[:, :NOISE_DRAWS] * self._scale)).tolist()

    def measure(self, r: float, accel: Vector3, faults: NavFaults) -> tuple[Vector3, Vector3]:
        """(specific force, angular rate) read for yaw rate ``r`` (rad/s) and the true specific
        force ``accel`` (m/s^2, body FRD); the biases walk one step after."""
        gb0, gb1, gb2, ab0, ab1, ab2, g0, g1, g2, a0, a1, a2 = self._noise()
        gd, ad = faults.gyro_drift, faults.accel_drift
        gyro = (gb0 + gd[0] + g0, gb1 + gd[1] + g1, r + gb2 + gd[2] + g2)
        force = (
            accel[0] + ab0 + ad[0] + a0,
            accel[1] + ab1 + ad[1] + a1,
            accel[2] + ab2 + ad[2] + a2,
        )
        return force, gyro
