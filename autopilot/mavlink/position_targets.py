"""SET_POSITION_TARGET_LOCAL_NED: GUIDED targets from a ground station or a script."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.statustext import statustext

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def local_ned(v: Onboard, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
    """Fly to the target; a refusal is said in a STATUSTEXT (the message has no ack)."""
    if msg.coordinate_frame != mavlink.MAV_FRAME_LOCAL_NED:
        return statustext("Position target refused: use MAV_FRAME_LOCAL_NED")
    ignore_yaw = msg.type_mask & mavlink.POSITION_TARGET_TYPEMASK_YAW_IGNORE
    yaw = math.nan if ignore_yaw else msg.yaw
    outcome = v.commander.guided_target(msg.x, msg.y, msg.z, yaw)
    return [] if outcome.accepted else statustext(outcome.text)
