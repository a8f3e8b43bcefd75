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
by it; satellites_visible, eph and epv (HDOP and VDOP x 100) and h_acc (mm) are the
receiver's last GPS_INPUT's, as AP_GPS passes them through (satellites 255 and eph/epv
"unknown" before it has given any); vel and cog are "unknown" (the fixes carry no velocity).
The message is in ArduSub's extended-status group and streams at that group's default,
SRn_EXT_STAT's 1 Hz, as SYS_STATUS does.
"""

from __future__ import annotations

import math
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
    eph = epv = UNKNOWN_U16
    h_acc = 0
    if fix == mavlink.GPS_FIX_TYPE_3D_FIX:
        est = v.navigator.estimate()
        geo = v.origin.to_geodetic(est.x, est.y, est.z)
        lat, lon, alt = round(geo.lat * 1e7), round(geo.lon * 1e7), round(geo.alt * 1e3)
        report = v.gps_report
        if report is None:
            satellites = UNKNOWN_SATELLITES
        else:
            satellites = min(report.satellites, UNKNOWN_SATELLITES - 1)
            eph, epv = _dop(report.hdop), _dop(report.vdop)
            h_acc = _millimetres(report.horiz_accuracy)
    return mavlink.MAVLink_gps_raw_int_message(
        int(v.sim_t * 1e6),
        fix,
        lat,
        lon,
        alt,
        eph,
        epv,
        UNKNOWN_U16,
        UNKNOWN_U16,
        satellites,
        h_acc=h_acc,
    )


def _dop(dop: float) -> int:
    """A dilution of precision as GPS_RAW_INT's eph/epv (x 100; unknown if not a number)."""
    if not math.isfinite(dop) or dop < 0.0:
        return UNKNOWN_U16
    return min(UNKNOWN_U16 - 1, round(dop * 100.0))


def _millimetres(metres: float) -> int:
    """An accuracy as GPS_RAW_INT's h_acc (mm; 0 when the receiver gave none)."""
    if not math.isfinite(metres) or metres < 0.0:
        return 0
    return min(0xFFFFFFFF, round(metres * 1e3))
