"""HOME_POSITION: the vehicle's home (the origin of the local frame at the surface, until a
mission's DO_SET_HOME moves it), in both frames; altitude negative below the surface."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "HOME_POSITION"
STREAM = Stream(MESSAGE, 0.2, 0.5)


def build(v: Onboard) -> mavlink.MAVLink_home_position_message:
    home = v.home
    x, y, z = v.commander.home
    return mavlink.MAVLink_home_position_message(
        round(home.lat * 1e7),
        round(home.lon * 1e7),
        round(home.alt * 1e3),
        x,
        y,
        z,
        [1.0, 0.0, 0.0, 0.0],
        0.0,
        0.0,
        0.0,
        int(v.sim_t * 1e6),
    )
