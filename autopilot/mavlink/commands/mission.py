"""MAV_CMD_MISSION_START and MAV_CMD_DO_SET_MISSION_CURRENT."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink.command_service import Reply
from auvlink.mavlink.values import whole_number

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def mission_start(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """AUTO from param1's item (0, the usual value, is the first); NaN, a fraction or an item
    the mission does not have is refused."""
    c = v.commander
    first = whole_number(msg.param1)
    if first is None or first >= max(len(c.mission), 1):
        return Reply.of(Outcome(False, f"Mission start refused: no item {msg.param1:g}"))
    return Reply.of(c.start_mission(first))


def set_mission_current(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    seq = whole_number(msg.param1)
    ok = seq is not None and v.missions.set_current(seq)
    return Reply.of(Outcome(ok, "" if ok else "no such mission item"))


HANDLERS = {
    mavlink.MAV_CMD_MISSION_START: mission_start,
    mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: set_mission_current,
}
