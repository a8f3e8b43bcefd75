"""The acoustic positioner (USBL): a transceiver on the surface at the origin fixes the vehicle
with noise that grows with the slant range, now and then an outlier, and the fix arrives after
the acoustic travel time plus processing (UsblSpec in auvlink/vehicle.py)."""

from __future__ import annotations

import math
import random

from auvlink.nav_readings import UsblFix
from auvlink.vehicle import UsblSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.readings import UsblReading


class Usbl:
    def __init__(self, spec: UsblSpec, rng: random.Random) -> None:
        self.spec = spec
        self._rng = rng

    def delay(self, slant_range: float) -> float:
        """s from the measurement to the fix's arrival: range / sound speed + processing."""
        return slant_range / self.spec.sound_speed + self.spec.processing

    def fix(self, state: VehicleState, faults: NavFaults) -> UsblReading | None:
        """The fix measured at ``state`` (to deliver ``delay`` later); None while lost. Every
        random number is drawn either way, so a dropout leaves the later fixes as they were."""
        s = self.spec
        rng = self._rng
        g = rng.gauss
        slant = math.sqrt(state.x * state.x + state.y * state.y + state.z * state.z)
        sd = s.noise + s.range_noise * slant
        x, y, z = state.x + g(0.0, sd), state.y + g(0.0, sd), state.z + g(0.0, sd)
        p = faults.usbl_outlier_probability
        size = faults.usbl_outlier_size
        chance, bearing, elevation = rng.random(), rng.random(), rng.random()
        if chance < (s.outlier_probability if p is None else p):
            length = s.outlier_size if size is None else size
            az = 2.0 * math.pi * bearing
            down = 2.0 * elevation - 1.0
            across = math.sqrt(1.0 - down * down)
            x += length * across * math.cos(az)
            y += length * across * math.sin(az)
            z += length * down
        if faults.usbl_lost:
            return None
        return UsblReading(UsblFix(state.t, x, y, z, slant), sd)
