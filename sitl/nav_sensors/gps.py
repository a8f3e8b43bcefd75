"""The GPS receiver: a horizontal fix with white noise while its antenna is out of the water
(depth under its max_depth) and no scenario takes it away (GpsSpec in auvlink/vehicle.py)."""

from __future__ import annotations

import random

from auvlink.nav_readings import GpsFix
from auvlink.vehicle import GpsSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.readings import GpsReading


class Gps:
    def __init__(self, spec: GpsSpec, rng: random.Random) -> None:
        self.spec = spec
        self._gauss = rng.gauss

    def fix(self, state: VehicleState, faults: NavFaults) -> GpsReading | None:
        """The fix at ``state``; None under water or lost (noise drawn either way)."""
        s = self.spec
        g = self._gauss
        x, y = state.x + g(0.0, s.noise), state.y + g(0.0, s.noise)
        if faults.gps_lost or state.z >= s.max_depth:
            return None
        return GpsReading(GpsFix(state.t, x, y), s.noise, s.satellites)
