"""HEARTBEAT: identity, type, mode, armed state and whether a failsafe is in force.

system_status is CRITICAL while a failsafe is in force (the vehicle will not go on by
itself, or its battery is low: ArduSub's any_failsafe_triggered); a failed thruster is not
one: the mission flies on without it, and STATUSTEXT and the bus say so. A change of mode or
of the armed state sends one at once, whatever changed it (a command, a button, a failsafe),
as ArduSub does on a mode change; the 1 Hz schedule stays as it was.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.mode_requests import base_mode_flags
from autopilot.mavlink.streams import Stream
from auvlink.mavlink.identity import IDENTITIES

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "HEARTBEAT"


def mode_and_arming(v: Onboard) -> tuple[int, bool]:
    """What a ground station must hear at once: the mode and whether the vehicle is armed."""
    return int(v.commander.mode), v.commander.armed


STREAM = Stream(MESSAGE, 1.0, 1.0, changes_with=mode_and_arming)
"""1 Hz in wall time too: ground stations time the link out on it."""


def build(v: Onboard) -> mavlink.MAVLink_heartbeat_message:
    c, fs = v.commander, v.failsafes
    state = mavlink.MAV_STATE_ACTIVE if c.armed else mavlink.MAV_STATE_STANDBY
    if fs.in_force:
        state = mavlink.MAV_STATE_CRITICAL
    return mavlink.MAVLink_heartbeat_message(
        mavlink.MAV_TYPE_SUBMARINE,
        IDENTITIES[v.identity],
        base_mode_flags(c.mode, c.armed),
        int(c.mode),
        state,
        3,
    )
