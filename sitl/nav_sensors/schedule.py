"""The sensor suite: every navigation sensor at its own rate in simulation time, their faults
and latencies, behind one call a simulator sample makes.

``NavSensors.sample(state, accel)`` takes the true state and the body's specific force
(``VehicleModel.specific_force()``) at one sample and returns the readings delivered at it: the
aiding readings first (pressure, DVL, GPS, USBL; in order of their measurement), the IMU frame
of the sample last, as the simulator sends them. Each reading carries its measurement time; a
reading with latency (the USBL's acoustic travel time, a DVL's or GPS's processing) is listed
at the first sample at or after it is due, so a latency is resolved to one sample period. It
is pure (no clock, no I/O): the simulator process and an in-process loop call it alike, and one
seed gives the same readings (each sensor draws from its own generator, so one sensor's fault
leaves the others' noise unchanged). The list is reused from call to call: read it before the
next sample.
"""

from __future__ import annotations

import heapq
import math
import random

from auvlink.nav_readings import ImuFrame
from auvlink.vehicle import SensorsSpec
from sitl.dynamics import VehicleState
from sitl.nav_sensors.cadence import TIME_TOLERANCE, Cadence
from sitl.nav_sensors.compass import Compass
from sitl.nav_sensors.dvl import Dvl
from sitl.nav_sensors.faults import NavFaults, Vector3
from sitl.nav_sensors.gps import Gps
from sitl.nav_sensors.imu import Imu
from sitl.nav_sensors.pressure import PressureSensor
from sitl.nav_sensors.readings import NavReading
from sitl.nav_sensors.usbl import Usbl


class NavSensors:
    """The vehicle's navigation sensors, sampled every ``period`` s of simulation time.

    ``faults`` is the fault state the scenario's player keeps (sitl/events.py); the suite reads
    it at every sample. ``seafloor_depth`` overrides the vehicle file's (a scenario's).
    """

    def __init__(
        self,
        spec: SensorsSpec,
        period: float,
        seed: int = 0,
        faults: NavFaults | None = None,
        seafloor_depth: float | None = None,
    ) -> None:
        def rng(name: str) -> random.Random:
            return random.Random(f"{seed}:{name}")

        self.spec = spec
        self.faults = faults if faults is not None else NavFaults()
        self.imu = Imu(spec.imu, period, rng("imu"))
        self.compass = Compass(spec.compass, rng("compass"))
        self.pressure = PressureSensor(spec.pressure, rng("pressure"))
        floor = spec.seafloor_depth if seafloor_depth is None else seafloor_depth
        self.dvl = Dvl(spec.dvl, rng("dvl"), floor)
        self.gps = Gps(spec.gps, rng("gps"))
        self.usbl = Usbl(spec.usbl, rng("usbl"))
        self._compass_at = Cadence(spec.compass.rate)
        self._pressure_at = Cadence(spec.pressure.rate)
        self._dvl_at = Cadence(spec.dvl.rate)
        self._gps_at = Cadence(spec.gps.rate)
        self._usbl_at = Cadence(spec.usbl.rate)
        self._in_flight: list[tuple[float, int, NavReading]] = []
        """Readings measured and not yet delivered: (due, order, reading), a heap."""
        self._order = 0
        self._aiding_next = 0.0
        """The earliest instant an aiding sensor measures or a reading in flight is due: most
        samples have neither, and skip every aiding sensor in one comparison."""
        self._out: list[NavReading] = []

    def sample(self, state: VehicleState, accel: Vector3) -> list[NavReading]:
        """The readings delivered at ``state.t``: aiding readings, then this sample's IMU frame."""
        t = state.t
        faults = self.faults
        out = self._out
        out.clear()
        if t + TIME_TOLERANCE >= self._aiding_next:
            self._aiding(state, faults)
        compass_at = self._compass_at
        if t + TIME_TOLERANCE >= compass_at.next and compass_at.due(t):
            mag = self.compass.measure(state.psi, faults)
        else:
            mag = None
        force, gyro = self.imu.measure(state.r, accel, faults)
        out.append(ImuFrame(t, force, gyro, mag))
        return out

    def _aiding(self, state: VehicleState, faults: NavFaults) -> None:
        """The aiding readings due at ``state.t`` into the output, the later ones in flight."""
        t = state.t
        aiding = not faults.aiding_lost
        out = self._out
        flight = self._in_flight
        while flight and flight[0][0] <= t + TIME_TOLERANCE:
            out.append(heapq.heappop(flight)[2])
        if self._pressure_at.due(t):
            reading = self.pressure.measure(t, state.z)
            if aiding:
                out.append(reading)
        if self._dvl_at.due(t):
            ping = self.dvl.ping(state, faults)
            if ping is not None and aiding:
                self._deliver(ping, t + self.spec.dvl.latency)
        if self._gps_at.due(t):
            fix = self.gps.fix(state, faults)
            if fix is not None and aiding:
                self._deliver(fix, t + self.spec.gps.latency)
        if self._usbl_at.due(t):
            acoustic = self.usbl.fix(state, faults)
            if acoustic is not None and aiding:
                self._deliver(acoustic, t + self.usbl.delay(acoustic.reading.slant_range))
        self._aiding_next = min(
            self._pressure_at.next, self._dvl_at.next, self._gps_at.next, self._usbl_at.next,
            flight[0][0] if flight else math.inf,
        )  # fmt: skip

    def _deliver(self, reading: NavReading, due: float) -> None:
        """List ``reading`` now if due now, else keep it in flight until ``due``."""
        if due <= reading.t + TIME_TOLERANCE:
            self._out.append(reading)
            return
        self._order += 1
        heapq.heappush(self._in_flight, (due, self._order, reading))
