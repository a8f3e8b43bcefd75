"""How the vehicle reads mode requests, and what its HEARTBEAT says of the mode it is in.

The numbers are ArduSub's (``auvlink.mavlink.modes``). MAVSDK treats a non-ArduPilot
autopilot as PX4 and starts missions with DO_SET_MODE(1, 4, 4), PX4's AUTO/MISSION: that must
enter AUTO too, and holds with DO_SET_MODE(1, 4, 3), PX4's AUTO/LOITER: POSHOLD.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.modes import Mode
from auvlink.mavlink.values import whole_number

PX4_MAIN_MODE_AUTO = 4
PX4_AUTO_SUB_MODES = {
    0: Mode.GUIDED,  # no sub-mode: ArduSub's GUIDED (4)
    3: Mode.POSHOLD,  # PX4's AUTO_LOITER: MAVSDK's hold() and pause_mission()
    4: Mode.AUTO,  # PX4's AUTO_MISSION: MAVSDK's start_mission()
}
"""DO_SET_MODE(1, 4, param3): what each PX4 AUTO sub-mode a client may send means here. The
others (takeoff, RTL, land, ...) have no counterpart on this vehicle and are refused rather
than taken for GUIDED: an RTL that silently held position would be worse than a refusal."""


class ModeRequestError(ValueError):
    """A mode request that names no mode this vehicle has."""


def decode_set_mode(base_mode: float, custom_mode: float, custom_sub_mode: float = 0.0) -> Mode:
    """The mode a DO_SET_MODE / SET_MODE asks for (param1/base_mode, param2, param3)."""
    base, number, sub = (whole_number(v) for v in (base_mode, custom_mode, custom_sub_mode))
    if base is None or number is None:
        raise ModeRequestError("mode parameters must be whole numbers")
    if not base & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        raise ModeRequestError("only custom modes are supported (set MAV_MODE_FLAG_CUSTOM_MODE)")
    if number == PX4_MAIN_MODE_AUTO:
        if sub not in PX4_AUTO_SUB_MODES:
            raise ModeRequestError(f"PX4 auto sub-mode {custom_sub_mode:g} is not a mode here")
        return PX4_AUTO_SUB_MODES[sub]
    try:
        return Mode(number)
    except ValueError:
        raise ModeRequestError(f"custom mode {number} is not a mode of this vehicle") from None


PILOT_INPUT_MODES = frozenset(
    {Mode.MANUAL, Mode.STABILIZE, Mode.ALT_HOLD, Mode.POSHOLD, Mode.SURFACE}
)
POSITION_MODES = frozenset({Mode.POSHOLD, Mode.GUIDED, Mode.AUTO})


def base_mode_flags(mode: Mode, armed: bool) -> int:
    """HEARTBEAT base_mode: custom mode enabled, armed, and the generic class of the mode:
    the sticks act (manual input), something is stabilised, a position is held or flown."""
    flags = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    if armed:
        flags |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    if mode in PILOT_INPUT_MODES:
        flags |= mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
    if mode is not Mode.MANUAL:
        flags |= mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
    if mode in POSITION_MODES:
        flags |= mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
    if mode is Mode.AUTO:
        flags |= mavlink.MAV_MODE_FLAG_AUTO_ENABLED
    return flags
