"""The simulated battery: charge drawn by the hotel load and the thrusters, voltage under load,
and the readings a smart battery gives.

The pack is the vehicle file's ``[battery]`` (``auvlink.vehicle.BatterySpec`` has the curve and
the current model). The simulator tells it the thrust each thruster is commanded and delivers
whenever the commands change (``load``) and the time as the physics advances (``advance``);
the charge used is the current's integral, the energy the power's (the voltage taken at the
start of each stretch of constant current). A scenario can take charge away at once
(``set_charge``, the ``battery-drain`` event) or fault the pack (``set_fault``: a failed cell's
voltage drop, the extra current of a short or a leak; the ``battery-fault`` event).

Empty, the pack's protection cuts it off: no current flows and the simulator gives the
thrusters nothing (the autopilot, which in a real vehicle would be dark too, still runs).
"""

from __future__ import annotations

from collections.abc import Sequence
from math import sqrt

from pymavlink.dialects.v20 import common as mavlink

from auvlink.records import BatteryReading
from auvlink.vehicle import BatterySpec

SECONDS_PER_HOUR = 3600.0


class Battery:
    """One pack: charge used, current drawn now, faults in force.

    The current is constant between two loads, so ``advance`` only counts the time and the
    charge and energy of that stretch are added when the load changes or the pack is read:
    one call a control period on the simulator's hot path instead of two.
    """

    def __init__(self, spec: BatterySpec, max_thrusts: Sequence[float]) -> None:
        self.spec = spec
        self._inverse_limits = [1.0 / m for m in max_thrusts]
        self._used_ah = 0.0
        self._energy_j = 0.0
        self._pending_s = 0.0
        self.voltage_drop = 0.0
        """V lost to a failed cell (a battery-fault event)."""
        self.extra_current = 0.0
        """A drawn besides the load: a short, water in a housing (a battery-fault event)."""
        self._thrust_current = 0.0

    @property
    def used_ah(self) -> float:
        self._settle()
        return self._used_ah

    @property
    def energy_j(self) -> float:
        self._settle()
        return self._energy_j

    @property
    def charge(self) -> float:
        """The share of the capacity left, 0..1."""
        return max(0.0, 1.0 - self.used_ah / self.spec.capacity)

    @property
    def depleted(self) -> bool:
        return self.used_ah >= self.spec.capacity

    @property
    def current(self) -> float:
        """A drawn now (none once the protection has cut the pack off)."""
        return 0.0 if self.depleted else self._amps()

    @property
    def voltage(self) -> float:
        """V at the terminals: the curve at this charge, less the sag and a failed cell."""
        return self._volts(self.current)

    def load(self, thrusts: Sequence[float], efficiency: Sequence[float]) -> None:
        """Each thruster's commanded thrust (N) and the share of it it delivers: the current
        they draw from here on (``BatterySpec.thruster_draw``, inlined: the hot path)."""
        self._settle()
        total = 0.0
        for f, e, k in zip(thrusts, efficiency, self._inverse_limits):  # noqa: B905 - one each
            x = f * e * k
            if x < 0.0:
                x = -x
            if x > 1.0:
                x = 1.0
            total += x * sqrt(x)
        self._thrust_current = self.spec.thruster_current * total

    def advance(self, dt: float) -> None:
        """``dt`` seconds at the present current."""
        self._pending_s += dt

    def set_charge(self, fraction: float) -> None:
        """Leave ``fraction`` (0..1) of the capacity in the pack, at once."""
        self._settle()
        self._used_ah = self.spec.capacity * (1.0 - min(1.0, max(0.0, fraction)))

    def set_fault(self, voltage_drop: float, extra_current: float) -> None:
        self._settle()
        self.voltage_drop = voltage_drop
        self.extra_current = extra_current

    def reading(self, t: float) -> BatteryReading:
        """What the pack's monitor reports at simulation time ``t``."""
        faults = 0
        if self.voltage_drop > 0.0:
            faults |= mavlink.MAV_BATTERY_FAULT_CELL_FAIL
        if self.depleted:
            faults |= mavlink.MAV_BATTERY_FAULT_DEEP_DISCHARGE
        if self.depleted:
            state = mavlink.MAV_BATTERY_CHARGE_STATE_FAILED
        elif faults or self.extra_current > 0.0:
            state = mavlink.MAV_BATTERY_CHARGE_STATE_UNHEALTHY
        else:
            state = mavlink.MAV_BATTERY_CHARGE_STATE_OK
        return BatteryReading(
            t,
            self.voltage,
            self.current,
            self.used_ah * 1000.0,
            self.energy_j,
            round(self.charge * 100.0),
            state,
            faults,
        )

    def _amps(self) -> float:
        return self.spec.hotel_current + self.extra_current + self._thrust_current

    def _volts(self, amps: float) -> float:
        charge = max(0.0, 1.0 - self._used_ah / self.spec.capacity)
        rest = self.spec.open_circuit_voltage(charge)
        return max(0.0, rest - amps * self.spec.internal_resistance - self.voltage_drop)

    def _settle(self) -> None:
        """Add the charge and energy of the time counted since the load last changed."""
        dt = self._pending_s
        if dt == 0.0:
            return
        self._pending_s = 0.0
        capacity = self.spec.capacity
        if self._used_ah >= capacity:
            return
        amps = self._amps()
        self._energy_j += self._volts(amps) * amps * dt
        self._used_ah = min(capacity, self._used_ah + amps * dt / SECONDS_PER_HOUR)
