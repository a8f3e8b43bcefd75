"""MAV_CMD_DO_SET_MODE, and the older SET_MODE message that MAVProxy and pymavlink send."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink.command_service import Reply
from autopilot.mavlink.mode_requests import ModeRequestError, decode_set_mode

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def set_mode(v: Onboard, base: float, custom: float, sub: float = 0.0) -> Reply:
    """Enter the mode (param1/base_mode, param2/custom_mode, param3/sub-mode) asks for."""
    try:
        mode = decode_set_mode(base, custom, sub)
    except ModeRequestError as exc:
        return Reply.of(Outcome(False, str(exc)))
    return Reply.of(v.commander.set_mode(mode))


def do_set_mode(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Enter the mode param2 (custom_mode) names, param1 (base_mode) with CUSTOM_MODE_ENABLED,
    param3 PX4's sub-mode under custom_mode 4 (see Modes). Refused: AUTO without a mission, a
    mode this vehicle does not fly."""
    return set_mode(v, msg.param1, msg.param2, msg.param3)


def set_mode_message(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """SET_MODE (the message): answered by a COMMAND_ACK of command 11, its message id."""
    return set_mode(v, msg.base_mode, msg.custom_mode)


HANDLERS = {mavlink.MAV_CMD_DO_SET_MODE: do_set_mode}
