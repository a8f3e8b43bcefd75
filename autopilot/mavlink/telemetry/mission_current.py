"""MISSION_CURRENT: the item being flown, the total and the mission's state.

Streamed without a mission too (state NO_MISSION), as ArduSub sends it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "MISSION_CURRENT"
STREAM = Stream(MESSAGE, 1.0, 2.0)


def build(v: Onboard) -> mavlink.MAVLink_mission_current_message:
    return v.missions.mission_current()
