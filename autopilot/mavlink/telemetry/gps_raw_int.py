"""GPS_RAW_INT: the GPS fix the vehicle has, which today is none: fix_type NO_GPS (0), no
satellites, every other field "unknown".

ArduPilot streams GPS_RAW_INT whether or not a GPS is fitted (AP_GPS::send_mavlink_gps_raw
with status NO_GPS), and clients wait for it: DroneKit's ``connect(wait_ready=True)`` counts
it among its default attributes. This vehicle's position comes from the simulator's
navigation fix, not from a GPS receiver, so claiming a GPS fix would be a lie that clients act
on (DroneKit's ``is_armable``, a ground station's GPS lock). The message is in ArduSub's
extended-status group and streams at that group's default, SRn_EXT_STAT's 1 Hz, as SYS_STATUS
does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "GPS_RAW_INT"
STREAM = Stream(MESSAGE, 1.0, 2.0)
UNKNOWN_U16 = 0xFFFF
"""eph, epv, vel and cog when not known (MAVLink's UINT16_MAX)."""


def gps_fix_type(v: Onboard) -> int:
    """The vehicle's GPS fix (GPS_FIX_TYPE): NO_GPS, as the vehicle has no GPS receiver; its
    position is the simulator's navigation fix."""
    return mavlink.GPS_FIX_TYPE_NO_GPS


def has_gps(v: Onboard) -> bool:
    """A GPS receiver is there (ArduPilot's ``status() > NO_GPS``): SYS_STATUS's GPS bit."""
    return gps_fix_type(v) > mavlink.GPS_FIX_TYPE_NO_GPS


def build(v: Onboard) -> mavlink.MAVLink_gps_raw_int_message:
    return mavlink.MAVLink_gps_raw_int_message(
        int(v.sim_t * 1e6),
        gps_fix_type(v),
        0,
        0,
        0,
        UNKNOWN_U16,
        UNKNOWN_U16,
        UNKNOWN_U16,
        UNKNOWN_U16,
        0,
    )
