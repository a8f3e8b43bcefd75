"""How numbers travel in MAVLink fields that were not made for them.

Command parameters are floats even where a whole number is meant (an item index, a mode, a
message id), and anyone on the link can send NaN there. Parameter values are floats too:
integers travel C-cast (ArduPilot's convention, which this vehicle declares) or bytewise
(PX4's, which MAVSDK uses for any autopilot it takes for PX4).
"""

from __future__ import annotations

import math
import struct

FORCE_ARM_DISARM = 21196.0
"""MAV_CMD_COMPONENT_ARM_DISARM param2 that forces arming or disarming past the vehicle's
checks (ArduPilot's and PX4's magic value)."""


def whole_number(value: float) -> int | None:
    """A float parameter that must be a whole number: the int, or None for NaN, infinities,
    fractions and negatives."""
    if not math.isfinite(value) or value < 0 or value != int(value):
        return None
    return int(value)


def float32(value: float) -> float:
    """``value`` as a MAVLink float field carries it."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def int_bits_as_float(value: int) -> float:
    """An int32's bits read as a float32: PX4's bytewise encoding of an integer parameter."""
    return struct.unpack("<f", struct.pack("<i", value))[0]


def float_bits_as_int(value: float) -> int:
    """A float32's bits read as an int32: the integer a bytewise-encoded value carries."""
    return struct.unpack("<i", struct.pack("<f", value))[0]


def looks_bytewise(value: float) -> bool:
    """True for a non-zero denormal: what a small integer becomes when its bits are sent as a
    float (3 arrives as 4.2e-45), a value no parameter of this vehicle can mean."""
    return value != 0.0 and abs(value) < 1e-30
