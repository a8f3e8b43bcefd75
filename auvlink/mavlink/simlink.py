"""The simulator link's conventions: who is who, the HEARTBEAT flags, the pose in ODOMETRY,
the battery's BATTERY_STATUS, the enclosure's SCALED_PRESSURE and leak SYS_STATUS.

The simulator speaks as component ``SIM_COMPONENT`` of the vehicle's system; the autopilot is
component 1. The simulator's HEARTBEAT custom_mode carries two flags the autopilot schedules
by, its ODOMETRY carries the fix as a real navigation sensor gives it, and a vehicle with a
battery sends BATTERY_STATUS as a smart battery on the vehicle's bus would
(``auvlink/mavlink/battery_status.py`` encodes it); its enclosure's internal barometer and
leak detector report as ArduSub's do (``auvlink/mavlink/enclosure.py``).
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

SIM_COMPONENT = mavlink.MAV_COMP_ID_USER1
"""Component id of the simulator on the simulator link (the autopilot is component 1)."""

LOCKSTEP_FLAG = 1
"""Bit of the simulator's HEARTBEAT custom_mode that says it waits for every answer."""
SIM_CLOCK_FLAG = 2
"""Bit of the simulator's HEARTBEAT custom_mode that says its time is not the wall clock's
(lockstep, or ``--speedup`` other than 1): the autopilot then ticks on simulation time, so its
control rate is a rate of the vehicle's time however fast that runs."""

LOCKSTEP_SPIN = 0.002
"""How long a lockstep peer polls for its partner's next datagram before sleeping: longer
than one turn of the partner, so the pair never pays for waking up in the steady state."""

BATTERY_PERIOD_S = 1.0
"""Seconds of simulation time between the simulator's BATTERY_STATUS: a smart battery's
rate, and at 100x in lockstep a hundred small datagrams a second beside ten thousand fixes."""
BATTERY_STALE_S = 5.0 * BATTERY_PERIOD_S
"""A battery reading older than this (simulation time) is no longer the battery's state."""

ENCLOSURE_PERIOD_S = 0.25
"""Seconds of simulation time between the enclosure's SCALED_PRESSURE and leak SYS_STATUS:
above the 3.3 Hz of ArduSub's three_hz_loop, which checks the leak, pressure and temperature
failsafes, and far below the fixes' rate."""

NAN21 = [math.nan] * 21
"""An ODOMETRY covariance that is not measured."""


def yaw_quaternion(psi: float) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a pure yaw rotation, as ODOMETRY and ATTITUDE_QUATERNION use."""
    return (math.cos(psi / 2.0), 0.0, 0.0, math.sin(psi / 2.0))


def quaternion_yaw(q) -> float:
    """The yaw (rad) of a quaternion (w, x, y, z)."""
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
