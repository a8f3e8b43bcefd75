"""Asking for messages: REQUEST_MESSAGE (and its older forms), SET_ and GET_MESSAGE_INTERVAL.

Rates are in simulation time under each stream's wall-clock cap (``autopilot.mavlink.streams``).
HEARTBEAT keeps its 1 Hz: ground stations time the link out on it. A MESSAGE_INTERVAL for a
message the vehicle cannot send is DENIED without a warning text: clients ask at each connect
for what PX4 has. A message asked for once that the vehicle cannot send (QGroundControl asks
for AVAILABLE_MODES, COMPONENT_METADATA and COMPONENT_INFORMATION at every connect) is FAILED
with no text, as ArduPilot's handle_command_request_message answers an id it has no sender
for (GCS_Common.cpp): QGroundControl reads every NOTICE or worse aloud. A param1 that is no
message id at all is DENIED with a text.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink import telemetry
from autopilot.mavlink.command_service import Reply
from auvlink.mavlink.values import whole_number

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

REFUSED = Reply(False)
CANNOT_SEND = Reply(False, result=mavlink.MAV_RESULT_FAILED)


def message_name(msgid_param: float) -> str:
    """The name of the message a command's float parameter gives the id of ("" if none)."""
    msgid = whole_number(msgid_param)
    entry = mavlink.mavlink_map.get(msgid) if msgid is not None else None
    return entry.msgname if entry is not None else ""


def _streamable(v: Onboard, msgid_param: float) -> str | None:
    """The message a MESSAGE_INTERVAL command means, if the vehicle can send it on its own."""
    name = message_name(msgid_param)
    if not name or name == "HEARTBEAT":
        return None
    if name not in v.streams.defaults and telemetry.build(name, v) is None:
        return None
    return name


def set_message_interval(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Stream message param1 every param2 us of simulation time (under its wall cap); 0 restores
    its default rate, -1 stops it. HEARTBEAT and a message the vehicle cannot send are refused
    without a text."""
    name = _streamable(v, msg.param1)
    if name is None:
        return REFUSED
    interval_us = msg.param2
    if interval_us == -1.0:
        v.streams.set_rate(name, 0.0)
    elif interval_us == 0.0:
        v.streams.set_rate(name, None)
    elif math.isfinite(interval_us) and interval_us > 0.0:
        v.streams.set_rate(name, 1e6 / interval_us)
    else:
        return Reply.of(Outcome(False, f"interval {interval_us:g} us is not an interval"))
    return Reply(True)


def get_message_interval(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """MESSAGE_INTERVAL after the ack: message param1's interval, us (-1: not streamed)."""
    name = _streamable(v, msg.param1)
    if name is None:
        return REFUSED
    interval = mavlink.MAVLink_message_interval_message(
        int(msg.param1), v.streams.interval_us(name)
    )
    return Reply(True, messages=(interval,))


def _send_message(v: Onboard, name: str) -> Reply:
    built = telemetry.build(name, v) if name else None
    if built is None:
        return CANNOT_SEND
    return Reply(True, messages=(built,))


def request_message(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Message param1, once, after the ack; param1 that is no whole number is bad input,
    DENIED with why; a message the vehicle cannot send is FAILED alone."""
    if whole_number(msg.param1) is None:
        return Reply.of(Outcome(False, f"param1 {msg.param1:g} is not a message id"))
    return _send_message(v, message_name(msg.param1))


def get_home_position(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """HOME_POSITION after the ack."""
    return _send_message(v, "HOME_POSITION")


def request_autopilot_capabilities(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """AUTOPILOT_VERSION after the ack."""
    return _send_message(v, "AUTOPILOT_VERSION")


HANDLERS = {
    mavlink.MAV_CMD_SET_MESSAGE_INTERVAL: set_message_interval,
    mavlink.MAV_CMD_GET_MESSAGE_INTERVAL: get_message_interval,
    mavlink.MAV_CMD_REQUEST_MESSAGE: request_message,
    mavlink.MAV_CMD_GET_HOME_POSITION: get_home_position,
    mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: request_autopilot_capabilities,
}
