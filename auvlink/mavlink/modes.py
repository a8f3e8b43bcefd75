"""The one mode table: ArduSub's custom_mode numbers and names.

pymavlink and MAVProxy map mode names to numbers by vehicle type (``mode AUTO`` sends 3 to a
submarine), so this vehicle uses ArduSub's numbers. ``Mode`` holds the modes this vehicle
flies; ``ARDUSUB_MODES`` names every ArduSub mode, so a ground station can print any number
it hears.
"""

from __future__ import annotations

from enum import IntEnum


class Mode(IntEnum):
    """ArduSub's numbers for the modes this vehicle flies."""

    STABILIZE = 0
    ALT_HOLD = 2
    AUTO = 3
    GUIDED = 4
    SURFACE = 9
    POSHOLD = 16
    MANUAL = 19


ARDUSUB_MODES = {
    0: "STABILIZE",
    1: "ACRO",
    2: "ALT_HOLD",
    3: "AUTO",
    4: "GUIDED",
    7: "CIRCLE",
    9: "SURFACE",
    16: "POSHOLD",
    19: "MANUAL",
    20: "MOTOR_DETECT",
    21: "SURFTRAK",
}
"""Every ArduSub mode by number (ArduSub's mode.h)."""


class UnknownMode(ValueError):  # noqa: N818 - reads as what the name is
    """A mode name that is not one of ArduSub's."""


def mode_number(name: str) -> int:
    """The custom_mode of an ArduSub mode name (any case) or of a number written as text.

    A ground station sends any ArduSub mode it is asked for; the vehicle refuses, out loud,
    the ones it does not fly.
    """
    key = name.strip().upper()
    if key.isdigit():
        return int(key)
    for number, known in ARDUSUB_MODES.items():
        if known == key:
            return number
    flown = ", ".join(m.name for m in Mode)
    raise UnknownMode(f"unknown mode '{name}' (this vehicle flies {flown})")


def mode_name(custom_mode: int) -> str:
    """ArduSub's name of a custom_mode number, or ``mode N`` for a number it does not have."""
    return ARDUSUB_MODES.get(custom_mode, f"mode {custom_mode}")
