"""The magnetometer: the earth's field rotated into the body frame, plus the hard-iron bias, a
scenario's bias step and white noise (CompassSpec in auvlink/vehicle.py). Its heading is
atan2(-y, x) of the corrected field (roll = pitch = 0)."""

from __future__ import annotations

import math
import random

from auvlink.vehicle import CompassSpec
from sitl.nav_sensors.faults import NavFaults, Vector3
from sitl.nav_sensors.normal import StandardNormal

GAUSS_PER_MGAUSS = 1e-3


class Compass:
    """Measures the field (gauss, body FRD) at heading ``psi``."""

    def __init__(self, spec: CompassSpec, rng: random.Random) -> None:
        self.earth_field = spec.earth_field
        self.hard_iron = tuple(b * GAUSS_PER_MGAUSS for b in spec.hard_iron)
        self._sd = spec.noise * GAUSS_PER_MGAUSS
        self._normal = StandardNormal(rng)

    def measure(self, psi: float, faults: NavFaults) -> Vector3:
        n, e, d = self.earth_field
        c, s = math.cos(psi), math.sin(psi)
        bx, by, bz = self.hard_iron
        fx, fy, fz = faults.compass_bias
        draw, sd = self._normal, self._sd
        k = GAUSS_PER_MGAUSS
        return (
            c * n + s * e + bx + fx * k + sd * draw(),
            c * e - s * n + by + fy * k + sd * draw(),
            d + bz + fz * k + sd * draw(),
        )
