"""The magnetometer: the earth's field rotated into the body frame, plus the hard-iron bias, a
scenario's bias step and white noise (CompassSpec in auvlink/vehicle.py). Its heading is
atan2(-y, x) of the corrected field (roll = pitch = 0)."""

from __future__ import annotations

import math
import random

import numpy as np

from auvlink.vehicle import CompassSpec
from sitl.nav_sensors.faults import NavFaults, Vector3
from sitl.nav_sensors.normal import NormalRows

GAUSS_PER_MGAUSS = 1e-3


class Compass:
    """Measures the field (gauss, body FRD) at heading ``psi``."""

    def __init__(self, spec: CompassSpec, rng: random.Random) -> None:
        self.earth_field = spec.earth_field
        self.hard_iron = tuple(b * GAUSS_PER_MGAUSS for b in spec.hard_iron)
        self._sd = spec.noise * GAUSS_PER_MGAUSS
        self._noise = NormalRows(rng, 3, self._block)

    def _block(self, draws: np.ndarray) -> list[list[float]]:
        """Per measurement: its noise on x, y and z (gauss)."""
        return (draws * self._sd).tolist()

    def measure(self, psi: float, faults: NavFaults) -> Vector3:
        n, e, d = self.earth_field
        c, s = math.cos(psi), math.sin(psi)
        bx, by, bz = self.hard_iron
        fx, fy, fz = faults.compass_bias
        nx, ny, nz = self._noise()
        k = GAUSS_PER_MGAUSS
        return (
            c * n + s * e + bx + fx * k + nx,
            c * e - s * n + by + fy * k + ny,
            d + bz + fz * k + nz,
        )
