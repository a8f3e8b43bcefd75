"""The navigation sensor: the pose a real vehicle measures (no velocity), with noise if asked."""

from __future__ import annotations

import random

from auvlink.geo import wrap_angle
from auvlink.records import NavFix
from sitl.dynamics import VehicleState


class NavSensor:
    """Samples the true pose; adds white Gaussian noise per axis from a seeded generator."""

    def __init__(self, seed: int = 0, noise: tuple[float, float, float, float] = (0, 0, 0, 0)):
        self._rng = random.Random(seed)
        self.noise = noise

    def measure(self, s: VehicleState) -> NavFix:
        nx, ny, nz, npsi = self.noise
        g = self._rng.gauss
        return NavFix(
            s.t,
            s.x + (g(0.0, nx) if nx else 0.0),
            s.y + (g(0.0, ny) if ny else 0.0),
            s.z + (g(0.0, nz) if nz else 0.0),
            wrap_angle(s.psi + g(0.0, npsi)) if npsi else s.psi,
        )
