"""ATTITUDE: the estimated heading and yaw rate (roll and pitch are 0 in 4 DOF)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "ATTITUDE"
STREAM = Stream(MESSAGE, 10.0)


def build(v: Onboard) -> mavlink.MAVLink_attitude_message | None:
    out = v.output
    if out is None:
        return None
    return mavlink.MAVLink_attitude_message(
        v.time_boot_ms, 0.0, 0.0, out.position[3], 0.0, 0.0, out.velocity[3]
    )
