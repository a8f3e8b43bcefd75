"""What a ground station does on a stack's link beyond tools/stack.py's commands."""

from __future__ import annotations

from pymavlink import mavutil


def param_set(stack, name: str, value: float):
    """PARAM_SET, resent until its PARAM_VALUE comes back (as ground stations do); the
    reply, or None."""
    m = stack.gcs()
    for _ in range(10):
        m.mav.param_set_send(
            stack.sysid, 1, name.encode(), value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32
        )
        reply = stack.recv("PARAM_VALUE", 1.0, lambda p: p.param_id == name)
        if reply is not None:
            return reply
    return None
