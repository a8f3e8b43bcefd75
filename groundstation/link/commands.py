"""Commands over the link: COMMAND_LONG until its ACK, and the ones a flight needs."""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.mavlink.modes import UnknownMode, mode_number
from auvlink.mavlink.values import FORCE_ARM_DISARM
from groundstation.link.core import LinkCore


def _enum_name(enum: str, value: int) -> str:
    entry = mavlink.enums[enum].get(value)
    return entry.name if entry is not None else f"{enum} {value}"


class Commands(LinkCore):
    """Mode changes, arming and mission start as acknowledged commands."""

    def command(self, command: int, *params: float) -> None:
        """COMMAND_LONG until COMMAND_ACK; resends carry confirmation 1, 2, ...

        A refusal is a UserError with the MAV_RESULT and the vehicle's latest STATUSTEXT.
        """
        if len(params) > 7:
            raise ValueError("COMMAND_LONG has 7 parameters")
        p = [float(v) for v in params] + [0.0] * (7 - len(params))
        ts, tc = self.target
        name = _enum_name("MAV_CMD", command)
        mark = len(self._texts)

        def acked(msg: mavlink.MAVLink_message) -> bool | None:
            if msg.get_type() != "COMMAND_ACK" or msg.command != command:
                return None
            if msg.result == mavlink.MAV_RESULT_ACCEPTED:
                return True
            if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
                return None
            texts = self._texts_since(mark)
            detail = f": {texts[-1]}" if texts else ""
            raise UserError(
                f"vehicle refused {name} with {_enum_name('MAV_RESULT', msg.result)}{detail}"
            )

        self._exchange(
            lambda attempt: mavlink.MAVLink_command_long_message(
                ts, tc, command, min(attempt, 255), *p
            ),
            acked,
            name,
        )

    def set_mode(self, mode: str | int) -> int:
        """Switch mode by ArduSub name (MANUAL, POSHOLD, AUTO, GUIDED, SURFACE) or number."""
        try:
            number = mode_number(mode) if isinstance(mode, str) else int(mode)
        except UnknownMode as exc:
            raise UserError(str(exc)) from None
        self.command(mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, number)
        return number

    def arm(self, force: bool = False) -> None:
        """Arm the thrusters."""
        self.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, FORCE_ARM_DISARM if force else 0)

    def disarm(self, force: bool = False) -> None:
        """Disarm the thrusters."""
        self.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, FORCE_ARM_DISARM if force else 0)

    def start_mission(self) -> None:
        """MAV_CMD_MISSION_START: AUTO from item 0."""
        self.command(mavlink.MAV_CMD_MISSION_START, 0, 0)
