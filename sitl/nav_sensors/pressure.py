"""The external pressure sensor: depth with white noise and an offset (PressureSpec in
auvlink/vehicle.py), read as the absolute pressure of its water by the autopilot's own depth
model (autopilot/core/depth_sensor.py), so BARO_SPEC_GRAV equal to the water's gives the depth
back."""

from __future__ import annotations

import random

from autopilot.core.depth_sensor import DepthSensor
from auvlink.vehicle import PressureSpec
from sitl.nav_sensors.readings import PressureReading


class PressureSensor:
    def __init__(self, spec: PressureSpec, rng: random.Random) -> None:
        self.spec = spec
        self._water = DepthSensor()
        self._water.specific_gravity = spec.specific_gravity
        self._gauss = rng.gauss

    def measure(self, t: float, z: float) -> PressureReading:
        s = self.spec
        depth = z + s.bias + self._gauss(0.0, s.noise)
        return PressureReading(t, self._water.pressure_hpa(depth), s.temperature)
