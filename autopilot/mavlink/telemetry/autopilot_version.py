"""AUTOPILOT_VERSION: what the vehicle can do and which software it runs, sent on request.

The capability bits are the protocols this vehicle really speaks (ground stations choose
their paths by them). ``flight_sw_version`` is the ArduSub release whose MAVLink behaviour the
vehicle follows, encoded as ArduPilot encodes it (major, minor, patch, release type: one byte
each), as a DEV build. Ground stations judge the firmware by it: QGroundControl's ArduSub
pages need 3.5 (the Sub frame page, the pilot and battery rows of Safety) and 3.5.3 (the
Motors page) (APMAutoPilotPlugin.cc), and it tells the user of an OFFICIAL build older than
the latest stable ArduSub to update (FirmwarePlugin.cc); a DEV build it leaves alone. This
project's own version goes where ArduPilot puts its git hash, ``flight_custom_version``:
eight ASCII bytes, NUL-padded, which QGroundControl shows as the firmware's hash.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from auvlink import __version__

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "AUTOPILOT_VERSION"
STREAM = None

ARDUSUB_VERSION = (4, 5, 0)
"""The ArduSub release whose MAVLink behaviour the vehicle implements (its modes, mission
convention, parameter and command protocols), numbered as ArduSub/version.h numbers it."""
CUSTOM_VERSION_BYTES = 8

CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_FTP
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
)


def software_version(
    version: tuple[int, int, int] = ARDUSUB_VERSION,
    release: int = mavlink.FIRMWARE_VERSION_TYPE_DEV,
) -> int:
    """``(major, minor, patch)`` and the release type as flight_sw_version: a byte each."""
    major, minor, patch = version
    return major << 24 | minor << 16 | patch << 8 | release


def custom_version(text: str = __version__) -> list[int]:
    """The project's version as flight_custom_version: its ASCII bytes, NUL-padded to 8."""
    raw = text.encode("ascii")
    if len(raw) > CUSTOM_VERSION_BYTES:
        raise ValueError(f"version {text!r} is longer than {CUSTOM_VERSION_BYTES} characters")
    return list(raw.ljust(CUSTOM_VERSION_BYTES, b"\0"))


def build(v: Onboard) -> mavlink.MAVLink_autopilot_version_message:
    return mavlink.MAVLink_autopilot_version_message(
        CAPABILITIES,
        software_version(),
        0,
        0,
        0,
        custom_version(),
        [0] * 8,
        [0] * 8,
        0,
        0,
        v.sysid,
    )
