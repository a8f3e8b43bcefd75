"""The external pressure sensor: depth with white noise and an offset (PressureSpec in
auvlink/vehicle.py); the message turns it into the water's pressure."""

from __future__ import annotations

import random

from auvlink.vehicle import PressureSpec
from sitl.nav_sensors.readings import PressureReading


class PressureSensor:
    def __init__(self, spec: PressureSpec, rng: random.Random) -> None:
        self.spec = spec
        self._gauss = rng.gauss

    def measure(self, t: float, z: float) -> PressureReading:
        s = self.spec
        depth = z + s.bias + self._gauss(0.0, s.noise)
        return PressureReading(t, depth, s.specific_gravity, s.temperature)
