"""GPS_RAW_INT: the vehicle's GPS as ArduPilot reports it: fix_type NO_GPS (0) until a GPS
receiver has spoken, 3D_FIX (3) while its fixes come (near the surface), NO_FIX (1) once they
have stopped for ``GPS_TIMEOUT_S`` (under water).

ArduPilot streams GPS_RAW_INT whether or not a GPS is fitted (AP_GPS::send_mavlink_gps_raw
with status NO_GPS), and clients wait for it: DroneKit's ``connect(wait_ready=True)`` counts
it among its default attributes, and its ``is_armable`` needs a fix better than 2D. A GPS
driven over MAVLink (GPS_TYPE 14, GPS_INPUT) is detected by its first message and falls back
to NO_FIX, not NO_GPS, when its messages stop for AP_GPS's GPS_TIMEOUT_MS. The receiver here is
the simulator's (GPS_INPUT id 0), whose fixes the estimator fuses; with the ideal pose
(``sitl --nav ideal``) the position is the simulator's navigation fix, not a GPS, and the
message says NO_GPS. While the fix holds, lat, lon and alt are the estimate's, just corrected
by it; satellites, eph and the accuracies are "unknown" (the estimator keeps only the fix's
position). The message is in ArduSub's extended-status group and streams at that group's
default, SRn_EXT_STAT's 1 Hz, as SYS_STATUS does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.navigation.history import GPS
from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "GPS_RAW_INT"
STREAM = Stream(MESSAGE, 1.0, 2.0)
GPS_TIMEOUT_S = 4.0
"""AP_GPS's GPS_TIMEOUT_MS: a receiver silent this long has no fix."""
UNKNOWN_U16 = 0xFFFF
"""eph, epv, vel and cog when not known (MAVLink's UINT16_MAX)."""
UNKNOWN_SATELLITES = 0xFF


def gps_fix_type(v: Onboard) -> int:
    """The vehicle's GPS fix (GPS_FIX_TYPE), from the GPS fixes its estimator has had."""
    nav = v.navigator
    if nav is None:
        return mavlink.GPS_FIX_TYPE_NO_GPS
    stats = nav.stats[GPS]
    if stats.fused + stats.gated + stats.refused == 0:
        return mavlink.GPS_FIX_TYPE_NO_GPS
    if nav.t - stats.last_t <= GPS_TIMEOUT_S:
        return mavlink.GPS_FIX_TYPE_3D_FIX
    return mavlink.GPS_FIX_TYPE_NO_FIX


def has_gps(v: Onboard) -> bool:
    """A GPS receiver is there (ArduPilot's ``status() > NO_GPS``): SYS_STATUS's GPS bit."""
    return gps_fix_type(v) > mavlink.GPS_FIX_TYPE_NO_GPS


def build(v: Onboard) -> mavlink.MAVLink_gps_raw_int_message:
    fix = gps_fix_type(v)
    lat = lon = alt = 0
    satellites = 0
    if fix == mavlink.GPS_FIX_TYPE_3D_FIX:
        est = v.navigator.estimate()
        geo = v.origin.to_geodetic(est.x, est.y, est.z)
        lat, lon, alt = round(geo.lat * 1e7), round(geo.lon * 1e7), round(geo.alt * 1e3)
        satellites = UNKNOWN_SATELLITES
    return mavlink.MAVLink_gps_raw_int_message(
        int(v.sim_t * 1e6),
        fix,
        lat,
        lon,
        alt,
        UNKNOWN_U16,
        UNKNOWN_U16,
        UNKNOWN_U16,
        UNKNOWN_U16,
        satellites,
    )
