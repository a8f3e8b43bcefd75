"""GLOBAL_POSITION_INT: the estimate about the geodetic origin; altitude negative below the
surface, as ArduSub reports it."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "GLOBAL_POSITION_INT"
STREAM = Stream(MESSAGE, 5.0)


def build(v: Onboard) -> mavlink.MAVLink_global_position_int_message | None:
    out = v.output
    if out is None:
        return None
    x, y, z, psi = out.position
    vx, vy, vz, _ = out.velocity
    geo = v.origin.to_geodetic(x, y, z)
    heading = round(math.degrees(psi) % 360.0 * 100) % 36000
    return mavlink.MAVLink_global_position_int_message(
        v.time_boot_ms,
        round(geo.lat * 1e7),
        round(geo.lon * 1e7),
        round(geo.alt * 1e3),
        round(geo.alt * 1e3),
        round(vx * 100),
        round(vy * 100),
        round(vz * 100),
        heading,
    )
