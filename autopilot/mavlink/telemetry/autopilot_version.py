"""AUTOPILOT_VERSION: what the vehicle can do and which software it runs, sent on request.

The capability bits are the protocols this vehicle really speaks (ground stations choose
their paths by them); the version is this project's own, encoded as ArduPilot encodes its
firmware version (major, minor, patch, release type: one byte each).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from auvlink import __version__

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "AUTOPILOT_VERSION"
STREAM = None

CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
)


def software_version(text: str = __version__) -> int:
    """``major.minor.patch`` as flight_sw_version: one byte each, then the release type."""
    major, minor, patch = (int(part) for part in text.split(".")[:3])
    return major << 24 | minor << 16 | patch << 8 | mavlink.FIRMWARE_VERSION_TYPE_OFFICIAL


def build(v: Onboard) -> mavlink.MAVLink_autopilot_version_message:
    return mavlink.MAVLink_autopilot_version_message(
        CAPABILITIES, software_version(), 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, v.sysid
    )
