"""Mission items on the wire: frames, the x/y scaling of MISSION_ITEM_INT, item <-> message,
and ArduPilot's home item.

MISSION_ITEM_INT carries x/y as integers: latitude/longitude x 1e7 in global frames, metres
x 1e4 in local ones (the MAVLink spec); the float MISSION_ITEM carries them as they are. A
``RawMissionItem`` keeps them as received, and these functions convert both ways.

Under ArduPilot's mission convention item 0 is home: QGroundControl and Mission Planner send it
in row 0 of every upload, and an ArduPilot vehicle answers a download of item 0 with its own
home, a NAV_WAYPOINT in MAV_FRAME_GLOBAL (AP_Mission::read_cmd_from_storage(0), then
mission_cmd_to_mavlink_int). Vehicle and ground station make it with ``home_item``.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from auvlink.records import RawMissionItem

MISSION = mavlink.MAV_MISSION_TYPE_MISSION

GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    }
)
"""Frames whose x/y are latitude/longitude: degrees x 1e7 in MISSION_ITEM_INT."""
LOCAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_LOCAL_NED,
        mavlink.MAV_FRAME_LOCAL_ENU,
        mavlink.MAV_FRAME_LOCAL_OFFSET_NED,
        mavlink.MAV_FRAME_BODY_NED,
        mavlink.MAV_FRAME_BODY_OFFSET_NED,
        mavlink.MAV_FRAME_BODY_FRD,
        mavlink.MAV_FRAME_LOCAL_FRD,
        mavlink.MAV_FRAME_LOCAL_FLU,
    }
)
"""Frames whose x/y are metres: metres x 1e4 in MISSION_ITEM_INT."""

_INT32 = (-(2**31), 2**31 - 1)


def xy_scale(frame: int) -> float:
    """How MISSION_ITEM_INT scales x/y against the float MISSION_ITEM for this frame."""
    if frame in GLOBAL_FRAMES:
        return 1e7
    if frame in LOCAL_FRAMES:
        return 1e4
    return 1.0


def home_item(lat: float, lon: float, alt: float) -> RawMissionItem:
    """Item 0 of an ArduPilot mission: home at ``lat``, ``lon`` (degrees), ``alt`` (m above the
    sea surface: negative below it), as a NAV_WAYPOINT in MAV_FRAME_GLOBAL_INT's integers."""
    return RawMissionItem(
        seq=0,
        frame=mavlink.MAV_FRAME_GLOBAL,
        command=mavlink.MAV_CMD_NAV_WAYPOINT,
        param1=0.0,
        param2=0.0,
        param3=0.0,
        param4=0.0,
        x=float(round(lat * 1e7)),
        y=float(round(lon * 1e7)),
        z=alt + 0.0,  # no -0.0: home at the surface is altitude 0
        autocontinue=1,
        is_int=True,
    )


def result_name(code: int) -> str:
    """MAV_MISSION_* name of a mission result code (the number if unknown)."""
    entry = mavlink.enums["MAV_MISSION_RESULT"].get(code)
    return entry.name if entry is not None else f"MAV_MISSION_RESULT {code}"


def command_name(command: int) -> str:
    """A MAV_CMD number's name without its prefix (NAV_WAYPOINT), or ``command N``."""
    entry = mavlink.enums["MAV_CMD"].get(command)
    return entry.name.removeprefix("MAV_CMD_") if entry is not None else f"command {command}"


def frame_name(frame: int) -> str:
    """A MAV_FRAME number's name without its prefix (LOCAL_NED), or the number."""
    entry = mavlink.enums["MAV_FRAME"].get(frame)
    return entry.name.removeprefix("MAV_FRAME_") if entry is not None else f"{frame}"


def item_from_message(msg: mavlink.MAVLink_message) -> RawMissionItem:
    """A received MISSION_ITEM_INT or MISSION_ITEM as it came (no rescaling)."""
    return RawMissionItem(
        seq=msg.seq,
        frame=msg.frame,
        command=msg.command,
        param1=msg.param1,
        param2=msg.param2,
        param3=msg.param3,
        param4=msg.param4,
        x=msg.x,
        y=msg.y,
        z=msg.z,
        autocontinue=msg.autocontinue,
        is_int=msg.get_type() == "MISSION_ITEM_INT",
    )


def _to_int(value: float) -> int:
    if not math.isfinite(value):
        return 0
    return min(max(round(value), _INT32[0]), _INT32[1])


def item_to_message(
    item: RawMissionItem,
    target_system: int,
    target_component: int,
    *,
    as_int: bool = True,
    current: bool = False,
) -> mavlink.MAVLink_message:
    """MISSION_ITEM_INT (``as_int``) or MISSION_ITEM for an item, rescaling x/y if needed."""
    scale = xy_scale(item.frame)
    if as_int:
        x, y = (item.x, item.y) if item.is_int else (item.x * scale, item.y * scale)
        cls = mavlink.MAVLink_mission_item_int_message
        x, y = _to_int(x), _to_int(y)
    else:
        x, y = (item.x / scale, item.y / scale) if item.is_int else (item.x, item.y)
        cls = mavlink.MAVLink_mission_item_message
    return cls(
        target_system,
        target_component,
        item.seq,
        item.frame,
        item.command,
        int(current),
        item.autocontinue,
        item.param1,
        item.param2,
        item.param3,
        item.param4,
        x,
        y,
        item.z,
        MISSION,
    )
