"""Flight modes with ArduSub's custom_mode numbers, and how mode requests are decoded.

pymavlink and MAVProxy map mode names to numbers by vehicle type (`mode AUTO` sends 3 to a
submarine), so the numbers are ArduSub's. MAVSDK treats a non-ArduPilot autopilot as PX4 and
starts missions with DO_SET_MODE(1, 4, 4), PX4's AUTO/MISSION: that must enter AUTO too.
"""

from __future__ import annotations

from enum import IntEnum

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink import whole_number


class Mode(IntEnum):
    """ArduSub's mode numbers for the modes this autopilot flies."""

    AUTO = 3
    GUIDED = 4
    SURFACE = 9
    POSHOLD = 16
    MANUAL = 19


PX4_MAIN_MODE_AUTO = 4
PX4_SUB_MODE_AUTO_MISSION = 4


class ModeRequestError(ValueError):
    """A mode request that names no mode this vehicle has."""


def mode_from_name(name: str) -> Mode:
    try:
        return Mode[name.strip().upper()]
    except KeyError:
        known = ", ".join(m.name for m in Mode)
        raise ModeRequestError(f"unknown mode '{name}' (modes: {known})") from None


def decode_set_mode(base_mode: float, custom_mode: float, custom_sub_mode: float = 0.0) -> Mode:
    """The mode a DO_SET_MODE / SET_MODE asks for (param1/base_mode, param2, param3)."""
    base, number, sub = (whole_number(v) for v in (base_mode, custom_mode, custom_sub_mode))
    if base is None or number is None:
        raise ModeRequestError("mode parameters must be whole numbers")
    if not base & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        raise ModeRequestError("only custom modes are supported (set MAV_MODE_FLAG_CUSTOM_MODE)")
    if number == PX4_MAIN_MODE_AUTO and sub == PX4_SUB_MODE_AUTO_MISSION:
        return Mode.AUTO
    try:
        return Mode(number)
    except ValueError:
        raise ModeRequestError(f"custom mode {number} is not a mode of this vehicle") from None


def base_mode_flags(mode: Mode, armed: bool) -> int:
    """HEARTBEAT base_mode: custom mode enabled, armed flag, and the generic class of the mode."""
    flags = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    if armed:
        flags |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    if mode is Mode.MANUAL:
        flags |= mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
    else:
        flags |= mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED | mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
    if mode is Mode.AUTO:
        flags |= mavlink.MAV_MODE_FLAG_AUTO_ENABLED
    return flags
