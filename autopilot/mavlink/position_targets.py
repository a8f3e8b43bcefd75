"""Targets from scripts and ground stations: SET_POSITION_TARGET_LOCAL_NED and _GLOBAL_INT,
and SET_ATTITUDE_TARGET. None has an ack, so every refusal is a STATUSTEXT.

type_mask is read as ArduPilot reads it: a group (position x, y, z; velocity; acceleration)
is ignored when any of its bits is set. Flown, as ArduSub flies them:
- position, velocity, or position and velocity (a moving target), with a heading (yaw) or a
  yaw rate, or neither;
- a depth alone: z kept with x and y ignored, or (GLOBAL_INT) latitude and longitude both 0,
  which ArduSub's documented depth script sends (type_mask 0xdfe, "x, y not used"); outside
  GUIDED this is the depth target of ALT_HOLD and POSHOLD;
- a heading alone (every group ignored, yaw kept).
The FORCE bit is ignored, as ArduSub ignores it (DroneKit's guide sends type_mask 0x0FF8, FORCE
set with the accelerations ignored); an acceleration group not ignored is refused, with the bit
or without it. Refused: accelerations (ArduSub does not fly them either), a group given in part,
a frame other than LOCAL_NED, LOCAL_OFFSET_NED, BODY_NED, BODY_OFFSET_NED (local) and GLOBAL,
GLOBAL_RELATIVE_ALT (+ _INT) (global; terrain frames need terrain data), non-finite values.
In BODY_NED and BODY_OFFSET_NED the position is an offset and the velocity is rotated by the
heading, as ArduSub does; the yaw is then relative to the heading. Velocity targets expire
after 3 s unless renewed (``autopilot/core/modes/guided.py``).

A MISSION_ITEM with current = 2 (``guided_item``, DroneKit's ``simple_goto``) is ArduSub's
do_guided: only in GUIDED, only NAV_WAYPOINT, flown as a position target facing along the leg
(ArduSub ignores param4 there too). Its altitude is the frame's as ArduSub reads it: above home
in the RELATIVE_ALT frames, above the surface (mean sea level) in GLOBAL. A target beyond the
range or depth limits is refused, MAV_MISSION_ERROR as ArduSub answers a refused destination.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.core.mission import MissionError
from autopilot.core.mission.reader import ItemReader
from autopilot.core.modes.guided import GuidedTarget
from auvlink.geo import wrap_angle
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.simlink import quaternion_yaw
from auvlink.mavlink.statustext import statustext
from auvlink.records import RawMissionItem

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

M = mavlink
X, Y, Z = (
    M.POSITION_TARGET_TYPEMASK_X_IGNORE,
    M.POSITION_TARGET_TYPEMASK_Y_IGNORE,
    M.POSITION_TARGET_TYPEMASK_Z_IGNORE,
)
POSITION = X | Y | Z
VELOCITY = (
    M.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | M.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | M.POSITION_TARGET_TYPEMASK_VZ_IGNORE
)
ACCELERATION = (
    M.POSITION_TARGET_TYPEMASK_AX_IGNORE
    | M.POSITION_TARGET_TYPEMASK_AY_IGNORE
    | M.POSITION_TARGET_TYPEMASK_AZ_IGNORE
)
YAW = M.POSITION_TARGET_TYPEMASK_YAW_IGNORE
YAW_RATE = M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
LOCAL_FRAMES = {
    M.MAV_FRAME_LOCAL_NED: (False, False),  # (offset from the vehicle, rotated by its heading)
    M.MAV_FRAME_LOCAL_OFFSET_NED: (True, False),
    M.MAV_FRAME_BODY_NED: (True, True),
    M.MAV_FRAME_BODY_OFFSET_NED: (True, True),
}
GLOBAL_FRAMES = frozenset(
    {
        M.MAV_FRAME_GLOBAL,
        M.MAV_FRAME_GLOBAL_INT,
        M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    }
)
RELATIVE_ALT_FRAMES = frozenset(
    {M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT}
)
ATTITUDE_IGNORE = M.ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE
THROTTLE_IGNORE = M.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE


class Refused(ValueError):  # noqa: N818 - reads as what happened to the target
    """A target this vehicle does not fly; the message says why."""


def _groups(mask: int) -> tuple[bool, bool, bool]:
    """(position given, z alone, velocity given) of a type_mask; Refused if not flown."""
    if (mask & ACCELERATION) != ACCELERATION:
        raise Refused("acceleration targets are not flown")
    ignored_pos, ignored_vel = mask & POSITION, mask & VELOCITY
    if ignored_pos not in (0, POSITION, X | Y):
        raise Refused("give x, y, z together (or z alone)")
    if ignored_vel not in (0, VELOCITY):
        raise Refused("give vx, vy, vz together")
    return ignored_pos != POSITION, ignored_pos == X | Y, ignored_vel == 0


def _heading(msg: mavlink.MAVLink_message, relative_to: float | None) -> tuple:
    """(yaw, yaw rate) the message keeps, each None if ignored; yaw relative in body frames."""
    yaw = None if msg.type_mask & YAW else msg.yaw
    rate = None if msg.type_mask & YAW_RATE else msg.yaw_rate
    if yaw is not None and relative_to is not None:
        yaw = wrap_angle(relative_to + yaw)
    return yaw, rate


def _say(outcome: Outcome) -> list[mavlink.MAVLink_message]:
    return [] if outcome.accepted else statustext(outcome.text)


def _refused(exc: Refused) -> list[mavlink.MAVLink_message]:
    return statustext(f"Position target refused: {exc}")


def local_ned(v: Onboard, msg: mavlink.MAVLink_message, now: float) -> list:
    """SET_POSITION_TARGET_LOCAL_NED."""
    try:
        offset, rotated = LOCAL_FRAMES[msg.coordinate_frame]
    except KeyError:
        return _refused(Refused(f"frame {msg.coordinate_frame} (use LOCAL_NED or a body frame)"))
    try:
        has_pos, z_only, has_vel = _groups(msg.type_mask)
    except Refused as exc:
        return _refused(exc)
    if (offset or rotated) and v.output is None:
        return _refused(Refused("no position estimate yet for a relative target"))
    here = v.output.position if v.output is not None else (0.0, 0.0, 0.0, 0.0)
    c, s = math.cos(here[3]), math.sin(here[3])

    def turn(a: float, b: float) -> tuple[float, float]:
        return (c * a - s * b, s * a + c * b) if rotated else (a, b)

    pos = vel = None
    if has_pos:
        x, y = turn(msg.x, msg.y)
        dz = msg.z
        pos = (here[0] + x, here[1] + y, here[2] + dz) if offset else (x, y, dz)
    if has_vel:
        vel = (*turn(msg.vx, msg.vy), msg.vz)
    yaw, rate = _heading(msg, here[3] if rotated else None)
    return _fly(v, pos, vel, yaw, rate, z_only, now)


def global_int(v: Onboard, msg: mavlink.MAVLink_message, now: float) -> list:
    """SET_POSITION_TARGET_GLOBAL_INT: alt is metres above the surface (negative below)."""
    if msg.coordinate_frame not in GLOBAL_FRAMES:
        return _refused(Refused(f"frame {msg.coordinate_frame} (use GLOBAL or GLOBAL_INT)"))
    mask = msg.type_mask
    unused_latlon = msg.lat_int == 0 and msg.lon_int == 0
    rest = VELOCITY | ACCELERATION | YAW | YAW_RATE
    if unused_latlon and mask & rest == rest:
        return _say(v.commander.depth_target(-msg.alt))  # ArduSub's depth script
    try:
        has_pos, z_only, has_vel = _groups(mask)
    except Refused as exc:
        return _refused(exc)
    pos = vel = None
    if has_pos:
        lat, lon = msg.lat_int / 1e7, msg.lon_int / 1e7
        if z_only:
            pos = (math.nan, math.nan, -msg.alt)
        elif abs(lat) > 90.0 or abs(lon) > 180.0:
            return _refused(Refused(f"latitude {lat:g} / longitude {lon:g} do not exist"))
        else:
            pos = v.origin.to_local(lat, lon, msg.alt)
    if has_vel:
        vel = (msg.vx, msg.vy, msg.vz)
    yaw, rate = _heading(msg, None)
    return _fly(v, pos, vel, yaw, rate, z_only, now)


def _fly(v: Onboard, pos, vel, yaw, rate, z_only: bool, now: float) -> list:
    c = v.commander
    if z_only and vel is None:
        if yaw is not None and not math.isfinite(yaw):  # checked before the depth is taken
            return _refused(Refused("the heading must be a number"))
        say = _say(c.depth_target(pos[2]))
        return say if yaw is None else say + _say(c.heading_target(yaw))
    if z_only:
        return _refused(Refused("a depth alone cannot go with a velocity"))
    if pos is None and vel is None:
        if yaw is not None:
            return _say(c.heading_target(yaw))
        if rate is not None:
            return _say(c.guided(GuidedTarget(yaw_rate=rate), now))
        return _refused(Refused("it sets nothing (every field ignored)"))
    return _say(c.guided(GuidedTarget(pos, vel, yaw, rate), now))


def attitude(v: Onboard, msg: mavlink.MAVLink_message, now: float) -> list:
    """SET_ATTITUDE_TARGET: the quaternion's heading (roll and pitch do not exist in 4 DOF).
    In GUIDED a thrust also given is a climb rate, 0.5 holding depth, as in ArduSub."""
    if msg.type_mask & ATTITUDE_IGNORE:
        return statustext("Attitude target refused: it carries no attitude")
    q = msg.q
    if not all(math.isfinite(x) for x in q) or sum(x * x for x in q) < 1e-6:
        return statustext("Attitude target refused: the quaternion is not a rotation")
    psi = quaternion_yaw(q)
    c = v.commander
    thrust = None if msg.type_mask & THROTTLE_IGNORE else msg.thrust
    if thrust is None or c.mode is not Mode.GUIDED:
        return _say(c.heading_target(psi))
    if not math.isfinite(thrust):
        return statustext("Attitude target refused: thrust must be a number")
    up = (min(max(thrust, 0.0), 1.0) - 0.5) * 2.0
    pilot = c.pilot
    climb = up * (pilot.speed_up if up > 0 else pilot.speed_down)
    return _say(c.guided(GuidedTarget(velocity=(0.0, 0.0, -climb), yaw=psi), now))


def guided_item(v: Onboard, item: RawMissionItem) -> tuple[int, str]:
    """A MISSION_ITEM with current = 2: the MAV_MISSION_* result and, refused, why."""
    c = v.commander
    if c.mode is not Mode.GUIDED:
        return M.MAV_MISSION_ERROR, "Guided waypoint refused: not in GUIDED"
    if item.command != M.MAV_CMD_NAV_WAYPOINT:
        return M.MAV_MISSION_ERROR, f"Guided item refused: command {item.command} (NAV_WAYPOINT)"
    if item.frame in RELATIVE_ALT_FRAMES:  # above home: home's depth added
        item = replace(item, z=item.z - c.home[2])
    try:
        position = ItemReader(item, v.origin, v.limits).position()
    except MissionError as exc:
        return M.MAV_MISSION_ERROR, f"Guided waypoint refused: {exc.message}"
    outcome = c.guided(GuidedTarget(position=position, yaw=math.nan))
    if not outcome.accepted:
        return M.MAV_MISSION_ERROR, outcome.text
    return M.MAV_MISSION_ACCEPTED, ""
