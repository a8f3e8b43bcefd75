"""MAV_CMD_DO_SET_HOME: where RETURN_TO_LAUNCH goes, as ArduSub takes it.

param1 1 (or a position of all zeros) is the vehicle's present position; otherwise param5,
param6, param7 (COMMAND_INT: x, y, z) give latitude, longitude and altitude (negative below the
surface). HOME_POSITION follows the ack at once, as ArduPilot sends it on a change.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink import telemetry
from autopilot.mavlink.command_service import Reply, location

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def set_home(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Home, where RETURN_TO_LAUNCH goes: param1 1 is here, 0 the location in param5, param6,
    param7 (COMMAND_INT: x, y, z; all 0: here); HOME_POSITION follows the ack. Refused: another
    param1, no estimate yet for here, not a location."""
    lat, lon, alt, _ = location(msg)
    if msg.param1 not in (0.0, 1.0):  # NaN too: never taken for "here"
        return Reply.of(Outcome(False, "Home refused: param1 must be 1 (here) or 0 (a place)"))
    if msg.param1 == 1.0 or (lat == 0.0 and lon == 0.0 and alt == 0.0):
        if v.output is None:
            return Reply.of(Outcome(False, "Home refused: no position estimate yet"))
        x, y, z, _ = v.output.position
        home = (x, y, max(z, 0.0))
    elif not all(map(math.isfinite, (lat, lon, alt))) or abs(lat) > 90.0 or abs(lon) > 180.0:
        return Reply.of(Outcome(False, "Home refused: not a location"))
    else:
        home = tuple(v.origin.to_local(lat, lon, alt))
    outcome = v.commander.set_home(home)
    if not outcome.accepted:
        return Reply.of(outcome)
    return Reply.of(outcome, telemetry.build("HOME_POSITION", v))


HANDLERS = {mavlink.MAV_CMD_DO_SET_HOME: set_home}
