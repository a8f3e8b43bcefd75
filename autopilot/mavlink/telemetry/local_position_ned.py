"""LOCAL_POSITION_NED: the observers' estimate of position and earth-frame velocity."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "LOCAL_POSITION_NED"
STREAM = Stream(MESSAGE, 10.0)


def build(v: Onboard) -> mavlink.MAVLink_local_position_ned_message | None:
    out = v.output
    if out is None:
        return None
    x, y, z, _ = out.position
    vx, vy, vz, _ = out.velocity
    return mavlink.MAVLink_local_position_ned_message(v.time_boot_ms, x, y, z, vx, vy, vz)
