"""POSITION_TARGET_LOCAL_NED: the reference being tracked (position, velocity, acceleration,
heading and yaw rate); none while nothing is tracked."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "POSITION_TARGET_LOCAL_NED"
STREAM = Stream(MESSAGE, 10.0)

EVERY_FIELD_SET = 0
"""type_mask: no field ignored, the acceleration fields are accelerations (not forces)."""


def build(v: Onboard) -> mavlink.MAVLink_position_target_local_ned_message | None:
    ref = v.commander.last_reference
    if v.output is None or ref is None:
        return None
    return mavlink.MAVLink_position_target_local_ned_message(
        v.time_boot_ms,
        mavlink.MAV_FRAME_LOCAL_NED,
        EVERY_FIELD_SET,
        *ref.pos[:3],
        *ref.vel[:3],
        *ref.acc[:3],
        ref.pos[3],
        ref.vel[3],
    )
