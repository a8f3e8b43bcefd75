"""The Doppler velocity log: body-frame velocity over the bottom with white noise, only with
bottom lock, i.e. between its minimum and maximum altitude above the seafloor and while no
scenario takes the lock away (DvlSpec in auvlink/vehicle.py)."""

from __future__ import annotations

import random

from auvlink.nav_readings import DvlReading
from auvlink.vehicle import DvlSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.faults import NavFaults
from sitl.nav_sensors.readings import DvlPing


class Dvl:
    """Pings at its cadence; each ping's ``interval`` is the time since the previous one,
    locked or not (the A50 reports every ping, with a validity flag)."""

    def __init__(self, spec: DvlSpec, rng: random.Random, seafloor_depth: float) -> None:
        self.spec = spec
        self.seafloor_depth = seafloor_depth
        self._gauss = rng.gauss
        self._last: float | None = None

    def altitude(self, z: float) -> float:
        """m above the seafloor at depth ``z`` (negative under it)."""
        return self.seafloor_depth - z

    def locked(self, z: float, faults: NavFaults) -> bool:
        s = self.spec
        return not faults.dvl_lock_lost and s.min_altitude <= self.altitude(z) <= s.max_altitude

    def ping(self, state: VehicleState, faults: NavFaults) -> DvlPing | None:
        """The report of a ping at ``state``; None without bottom lock. The noise is drawn
        either way, so a lock loss leaves the later pings' noise as it would have been."""
        s = self.spec
        t = state.t
        dt = t - self._last if self._last is not None else 1.0 / s.rate
        self._last = t
        g, sd = self._gauss, s.noise
        u, v, w = state.u + g(0.0, sd), state.v + g(0.0, sd), state.w + g(0.0, sd)
        if not self.locked(state.z, faults):
            return None
        return DvlPing(
            DvlReading(t, u, v, w), dt, s.fom, self.altitude(state.z), s.min_altitude,
            s.max_altitude,
        )  # fmt: skip
