"""POSITION_TARGET_LOCAL_NED: the reference being tracked (position, velocity, acceleration,
heading and yaw rate). Axes the pilot drives have no reference: their ignore bits are set
and their fields 0. None while nothing is tracked: disarmed, and while the navigation failsafe
holds (the loops get no reference then and the thrusters are at zero, though the commander
keeps the last one to start from on recovery)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "POSITION_TARGET_LOCAL_NED"
STREAM = Stream(MESSAGE, 10.0)

M = mavlink
AXIS_IGNORE = (
    M.POSITION_TARGET_TYPEMASK_X_IGNORE
    | M.POSITION_TARGET_TYPEMASK_VX_IGNORE
    | M.POSITION_TARGET_TYPEMASK_AX_IGNORE,
    M.POSITION_TARGET_TYPEMASK_Y_IGNORE
    | M.POSITION_TARGET_TYPEMASK_VY_IGNORE
    | M.POSITION_TARGET_TYPEMASK_AY_IGNORE,
    M.POSITION_TARGET_TYPEMASK_Z_IGNORE
    | M.POSITION_TARGET_TYPEMASK_VZ_IGNORE
    | M.POSITION_TARGET_TYPEMASK_AZ_IGNORE,
    M.POSITION_TARGET_TYPEMASK_YAW_IGNORE | M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE,
)
"""type_mask bits of each axis (x, y, z, psi); the acceleration fields are accelerations."""


def build(v: Onboard) -> mavlink.MAVLink_position_target_local_ned_message | None:
    ref = v.commander.last_reference
    if v.output is None or ref is None or v.failsafes.nav_latched:
        return None
    free = [math.isnan(p) for p in ref.pos]
    if all(free):
        return None
    mask = 0
    for axis, is_free in enumerate(free):
        if is_free:
            mask |= AXIS_IGNORE[axis]

    def kept(values: tuple[float, ...]) -> list[float]:
        return [0.0 if f else value for value, f in zip(values, free, strict=True)]

    pos, vel, acc = kept(ref.pos), kept(ref.vel), kept(ref.acc)
    return mavlink.MAVLink_position_target_local_ned_message(
        v.time_boot_ms,
        mavlink.MAV_FRAME_LOCAL_NED,
        mask,
        *pos[:3],
        *vel[:3],
        *acc[:3],
        pos[3],
        vel[3],
    )
