"""MAV_CMD_DO_REPOSITION: go to a location (QGroundControl's "go to location", MAVSDK's
``goto_location``), in COMMAND_INT (latitude and longitude x 1e7 in x and y) or COMMAND_LONG
(degrees in param5 and param6); alt in param7/z, metres above the surface (negative below).

param1 is the speed (-1, any negative, or NaN as MAVSDK sends it: the default), param2's
bit MAV_DO_REPOSITION_FLAGS_CHANGE_MODE enters GUIDED first (otherwise the vehicle must
already be in GUIDED, as ArduPilot asks), param4 the heading in degrees (NaN: along the leg).
The loiter radius (param3) has no meaning for a vehicle that holds station. Terrain frames
are refused. A refusal changes nothing: the target is checked before the mode changes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.core.modes.guided import GuidedTarget
from autopilot.mavlink.command_service import Reply, location
from autopilot.mavlink.position_targets import GLOBAL_FRAMES
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.values import whole_number

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def reposition(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Fly in GUIDED to latitude, longitude in param5, param6 (COMMAND_INT: x, y x 1e7), altitude
    in param7 / z (m, negative below the surface): param1 the speed, m/s (negative or NaN: the
    cruise speed), param2 bit CHANGE_MODE enters GUIDED first, param4 the heading, deg (NaN: along
    the leg). Refused: not in GUIDED without CHANGE_MODE, a terrain or local frame, a speed
    above the vehicle's, not a location."""
    lat, lon, alt, frame = location(msg)
    if frame not in GLOBAL_FRAMES:
        return Reply.of(Outcome(False, f"Reposition refused: frame {frame} is not a global frame"))
    if not all(math.isfinite(x) for x in (lat, lon, alt)) or abs(lat) > 90 or abs(lon) > 180:
        return Reply.of(Outcome(False, "Reposition refused: not a location"))
    speed = None if math.isnan(msg.param1) or msg.param1 < 0.0 else msg.param1
    if speed is not None and not 0.0 < speed <= v.limits.max_speed:
        return Reply.of(
            Outcome(False, f"Reposition refused: speed {speed:g} m/s (0-{v.limits.max_speed:g})")
        )
    x, y, depth = v.origin.to_local(lat, lon, alt)
    yaw = math.radians(msg.param4) if math.isfinite(msg.param4) else math.nan
    target = GuidedTarget(position=(x, y, depth), yaw=yaw, speed=speed)
    c = v.commander
    if c.mode is not Mode.GUIDED:  # everything checked before the mode changes
        flags = whole_number(msg.param2) or 0
        if not flags & mavlink.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE:
            return Reply.of(Outcome(False, "Reposition refused: not in GUIDED"))
        if not c.armed:
            return Reply.of(Outcome(False, "Reposition refused: disarmed"))
        problem = c.target_problem(target)
        if problem:
            return Reply.of(Outcome(False, f"Reposition refused: {problem}"))
        entered = c.set_mode(Mode.GUIDED)
        if not entered.accepted:
            return Reply.of(entered)
    return Reply.of(c.guided(target))


HANDLERS = {mavlink.MAV_CMD_DO_REPOSITION: reposition}
