"""Who the vehicle says it is, and what follows from it for the clients.

Ground stations choose their behaviour by HEARTBEAT.autopilot. With
``MAV_AUTOPILOT_ARDUPILOTMEGA`` and ``MAV_TYPE_SUBMARINE``, QGroundControl loads its ArduSub
plugin (mode names, sub instruments, joystick) and MAVSDK, MAVProxy and pymavlink use
ArduPilot's conventions, among them ArduPilot's mission convention: item 0 is home and is not
flown. ``generic`` (``MAV_AUTOPILOT_GENERIC``) is for clients that only speak PX4's dialect
of modes (MAVSDK's mission and hold calls); item 0 is then the first real item, as PX4 has it.
"""

from __future__ import annotations

from typing import Literal

from pymavlink.dialects.v20 import common as mavlink

Identity = Literal["ardupilot", "generic"]
IDENTITIES: dict[str, int] = {
    "ardupilot": mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
    "generic": mavlink.MAV_AUTOPILOT_GENERIC,
}
"""HEARTBEAT.autopilot of each identity."""


def home_is_item_zero(autopilot: int) -> bool:
    """True when a vehicle with this HEARTBEAT.autopilot keeps home in mission item 0."""
    return autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
