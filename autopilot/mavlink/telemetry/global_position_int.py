"""GLOBAL_POSITION_INT: the estimate about the geodetic origin; alt above mean sea level (the
surface) and relative_alt above home, both negative below, as ArduSub reports them.

ArduSub sends alt as the location's altitude above mean sea level in mm and relative_alt as the
height above home (GCS_MAVLINK::global_position_int_alt / _relative_alt). A client may take an
alt of exactly 0 for "not known yet": DroneKit keeps ``location.global_frame`` at None until
the first non-zero alt. A vehicle resting at the surface is exactly there in the simulator, so
an alt that rounds to 0 mm is sent as -1 mm (1 mm below the surface, within the resolution of
any depth sensor); relative_alt is not nudged.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "GLOBAL_POSITION_INT"
STREAM = Stream(MESSAGE, 5.0)
AT_THE_SURFACE_MM = -1
"""alt sent for an altitude that rounds to 0 mm: a known altitude, not "none yet"."""


def build(v: Onboard) -> mavlink.MAVLink_global_position_int_message | None:
    out = v.output
    if out is None:
        return None
    x, y, z, psi = out.position
    vx, vy, vz, _ = out.velocity
    geo = v.origin.to_geodetic(x, y, z)
    heading = round(math.degrees(psi) % 360.0 * 100) % 36000
    alt_mm = round(geo.alt * 1e3) or AT_THE_SURFACE_MM
    above_home_mm = round((v.commander.home[2] - z) * 1e3)
    return mavlink.MAVLink_global_position_int_message(
        v.time_boot_ms,
        round(geo.lat * 1e7),
        round(geo.lon * 1e7),
        alt_mm,
        above_home_mm,
        round(vx * 100),
        round(vy * 100),
        round(vz * 100),
        heading,
    )
