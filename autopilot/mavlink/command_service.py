"""Commands from the ground station: COMMAND_LONG and COMMAND_INT, and the one place that acks.

Each MAV_CMD the vehicle knows has its handler in ``autopilot/mavlink/commands/`` (one module
per family, as ArduPilot's ``handle_MAV_CMD_*``): it takes the vehicle and the message and
returns a ``Reply``. Here the reply becomes what the ground station hears: the reason as a
STATUSTEXT first (ArduPilot sends it so), then the COMMAND_ACK, then any messages the command
asked for. A command with no handler is UNSUPPORTED; one refused is DENIED unless its reply
names another result.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from auvlink.mavlink.statustext import statustext

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


@dataclass(frozen=True)
class Reply:
    """A command's answer: accepted or not, the reason to say, and messages to send after
    the ack (the message a REQUEST_MESSAGE asked for, a notice)."""

    accepted: bool
    text: str = ""
    messages: tuple[mavlink.MAVLink_message, ...] = ()
    result: int | None = None
    """The MAV_RESULT when it is neither ACCEPTED nor DENIED (ArduPilot's FAILED for a
    message it cannot send)."""

    @classmethod
    def of(cls, outcome: Outcome, *messages: mavlink.MAVLink_message) -> Reply:
        return cls(outcome.accepted, outcome.text, messages)


Handler = Callable[["Onboard", mavlink.MAVLink_message], Reply]


def location(msg: mavlink.MAVLink_message) -> tuple[float, float, float, int]:
    """(lat, lon, alt, frame) of a command that carries a position: COMMAND_INT has them in
    x, y (degrees x 1e7) and z; COMMAND_LONG in param5, param6 (degrees) and param7."""
    if msg.get_type() == "COMMAND_INT":
        return msg.x / 1e7, msg.y / 1e7, msg.z, msg.frame
    return msg.param5, msg.param6, msg.param7, mavlink.MAV_FRAME_GLOBAL


class CommandService:
    """Dispatches commands to their handlers and acknowledges every one."""

    def __init__(self, onboard: Onboard, handlers: dict[int, Handler]) -> None:
        self.onboard = onboard
        self.handlers = handlers
        self.received = 0
        self.refused = 0

    def handle(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """Answer a COMMAND_LONG or COMMAND_INT."""
        self.received += 1
        handler = self.handlers.get(msg.command)
        reply = handler(self.onboard, msg) if handler is not None else None
        return self.acknowledge(msg.command, reply, msg)

    def acknowledge(
        self, command: int, reply: Reply | None, msg: mavlink.MAVLink_message
    ) -> list[mavlink.MAVLink_message]:
        """What the ground station hears of ``reply`` to ``command`` (None: unsupported)."""
        if reply is None:
            result = mavlink.MAV_RESULT_UNSUPPORTED
        elif reply.result is not None:
            result = reply.result
        elif reply.accepted:
            result = mavlink.MAV_RESULT_ACCEPTED
        else:
            result = mavlink.MAV_RESULT_DENIED
        if result != mavlink.MAV_RESULT_ACCEPTED:
            self.refused += 1
        out: list[mavlink.MAVLink_message] = []
        if reply is not None and reply.text:
            severity = mavlink.MAV_SEVERITY_INFO if reply.accepted else mavlink.MAV_SEVERITY_WARNING
            out += statustext(reply.text, severity)
        out.append(
            mavlink.MAVLink_command_ack_message(
                command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            )
        )
        if reply is not None:
            out += reply.messages
        return out
