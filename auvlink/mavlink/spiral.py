"""The paper's spiral (eq. 36) as a MAVLink mission, for the ground station and the tools.

Speed is along the path in three dimensions: eq. 36 moves at 0.1 m/s around its circle and
1 m/s down, so the mission asks for sqrt(0.1^2 + 1^2) = 1.005 m/s along the helix.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.mission_items import xy_scale
from auvlink.records import RawMissionItem

Vec3 = tuple[float, float, float]


def paper_spiral_mission(
    depth: float = 1000.0,
    radius: float = 10.0,
    omega: float = 0.01,
    descent_rate: float = 1.0,
    heading_deg: float = 60.0,
    start_depth: float = 0.0,
) -> list[RawMissionItem]:
    """The paper's spiral (eq. 36) as MISSION_ITEM_INT records in MAV_FRAME_LOCAL_NED.

    Eq. 36 starts at (0, R, 0), bearing 90 deg from the centre, and its bearing then decreases
    (counter-clockwise seen from above, hence a negative LOITER_TURNS radius). The items: hold
    heading ``heading_deg``; a waypoint at eq. 36's start point (at the default cruise speed);
    the speed along the path of eq. 36, sqrt((R omega)^2 + descent_rate^2); and the helix of
    ``depth / descent_rate * omega / (2 pi)`` turns down to ``start_depth + depth``.
    """
    if min(depth, radius, omega, descent_rate) <= 0.0:
        raise ValueError("depth, radius, omega and descent_rate must be positive")
    speed = math.hypot(radius * omega, descent_rate)
    turns = depth / descent_rate * omega / (2.0 * math.pi)
    end_depth = start_depth + depth
    scale = xy_scale(mavlink.MAV_FRAME_LOCAL_NED)

    def item(seq: int, command: int, frame: int, params: tuple, xyz: Vec3) -> RawMissionItem:
        x, y, z = xyz
        return RawMissionItem(
            seq, frame, command, *params, float(round(x * scale)), float(round(y * scale)), z
        )

    local, none = mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_MISSION
    return [
        item(0, mavlink.MAV_CMD_CONDITION_YAW, none, (heading_deg, 0.0, 0.0, 0.0), (0, 0, 0)),
        item(
            1,
            mavlink.MAV_CMD_NAV_WAYPOINT,
            local,
            (0.0, 0.0, 0.0, math.nan),
            (0, radius, start_depth),
        ),
        item(2, mavlink.MAV_CMD_DO_CHANGE_SPEED, none, (1.0, speed, -1.0, 0.0), (0, 0, 0)),
        item(
            3,
            mavlink.MAV_CMD_NAV_LOITER_TURNS,
            local,
            (turns, 0.0, -radius, math.nan),
            (0, 0, end_depth),
        ),
    ]
