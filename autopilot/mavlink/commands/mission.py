"""MAV_CMD_MISSION_START and MAV_CMD_DO_SET_MISSION_CURRENT, their params MAVLink seqs.

ArduSub denies MISSION_START with a first or last item (GCS_MAVLINK_Sub); this vehicle takes
param1 as the first item to fly, as the MAVLink spec has it (0: from the start; under
ArduPilot's convention 0 is home, so the first item after it), and refuses a param2 that would
stop the mission early, which it does not do. DO_SET_MISSION_CURRENT's param2 = 1 clears the
DO_JUMP counts (the spec's "reset mission").
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink.command_service import Reply
from auvlink.mavlink.values import whole_number

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def mission_start(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """AUTO from item param1 (0: from the start; under ArduPilot's convention item 0 is home, so
    item 1), DO_JUMP counts cleared; param2 0 or the last item. Refused: no mission, an item it
    has not, a param2 that would end the mission early."""
    first, last = whole_number(msg.param1), whole_number(msg.param2)
    if first is None:
        return Reply.of(Outcome(False, f"Mission start refused: param1 {msg.param1:g} is no item"))
    count = len(v.missions.items)
    if last not in (0, count - 1):
        return Reply.of(
            Outcome(False, "Mission start refused: param2 (last item) must be 0 or the last item")
        )
    return Reply.of(v.commander.start_mission(first))


def set_mission_current(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Item param1 is flown next, as MISSION_SET_CURRENT; param2 1 clears the DO_JUMP counts
    (MAVLink's "reset mission"), 0 keeps them. Refused: no such item, param2 not 0 or 1."""
    seq = whole_number(msg.param1)
    if msg.param2 not in (0.0, 1.0):
        return Reply.of(Outcome(False, "param2 (reset jumps) must be 0 or 1"))
    ok = seq is not None and v.missions.set_current(seq, reset_jumps=msg.param2 == 1.0)
    return Reply.of(Outcome(ok, "" if ok else f"no mission item {msg.param1:g}"))


HANDLERS = {
    mavlink.MAV_CMD_MISSION_START: mission_start,
    mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: set_mission_current,
}
