"""Typed records that cross module and process boundaries.

Records made on every control tick are slotted, not frozen, dataclasses: a frozen one costs
four times as much to create. They are treated as immutable all the same.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(slots=True)
class NavFix:
    """A navigation fix as a real vehicle's sensors give it: earth-frame pose, no velocity.

    Any field the sensors do not measure is NaN (a dropout of that channel).
    """

    t: float
    x: float
    y: float
    z: float
    psi: float


@dataclass(frozen=True)
class RawMissionItem:
    """One mission item as the MAVLink mission protocol carries it, before interpretation.

    x and y are as received: for MISSION_ITEM_INT the integer fields (lat/lon * 1e7, or local
    metres * 1e4), for the float MISSION_ITEM the float values; ``is_int`` says which.
    """

    seq: int
    frame: int
    command: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: float
    y: float
    z: float
    autocontinue: int = 1
    is_int: bool = True


@dataclass(frozen=True)
class BatteryReading:
    """What a smart battery reports (BATTERY_STATUS): NaN, or -1 for ``remaining``, where it
    does not say. ``t`` is the simulation time the reading was taken (or received) at."""

    t: float
    voltage: float
    """V at the terminals."""
    current: float
    """A drawn, positive when discharging."""
    consumed_mah: float
    consumed_j: float
    remaining: int
    """Percent of the capacity left, -1 unknown."""
    charge_state: int = 0
    """MAV_BATTERY_CHARGE_STATE as the battery itself judges it (0 undefined)."""
    faults: int = 0
    """MAV_BATTERY_FAULT bits."""
