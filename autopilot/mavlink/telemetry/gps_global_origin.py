"""GPS_GLOBAL_ORIGIN: the geodetic origin of the local frame (``autopilot --origin``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "GPS_GLOBAL_ORIGIN"
STREAM = Stream(MESSAGE, 0.2, 0.5)


def build(v: Onboard) -> mavlink.MAVLink_gps_global_origin_message:
    o = v.origin
    return mavlink.MAVLink_gps_global_origin_message(
        round(o.lat * 1e7), round(o.lon * 1e7), 0, int(v.sim_t * 1e6)
    )
