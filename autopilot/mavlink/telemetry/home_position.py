"""HOME_POSITION: home is the origin of the local frame, at the surface."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "HOME_POSITION"
STREAM = Stream(MESSAGE, 0.2, 0.5)


def build(v: Onboard) -> mavlink.MAVLink_home_position_message:
    o = v.origin
    return mavlink.MAVLink_home_position_message(
        round(o.lat * 1e7),
        round(o.lon * 1e7),
        0,
        0.0,
        0.0,
        0.0,
        [1.0, 0.0, 0.0, 0.0],
        0.0,
        0.0,
        0.0,
        int(v.sim_t * 1e6),
    )
