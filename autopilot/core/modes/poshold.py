"""POSHOLD (16): station keeping at the pose held when entered; the sticks move the held point.

Forward and lateral sticks move the held position at up to PILOT_SPEED in the body frame
(rotated by the heading being held), throttle moves the depth as in ALT_HOLD, yaw turns the
heading as in STABILIZE; released, each axis brakes and holds where it stopped. With neutral
sticks the reference is the entry pose exactly, so the loops hold it against currents.
"""

from __future__ import annotations

import math

from autopilot.core.axis_reference import AxisReference
from autopilot.core.modes import ModeContext, Setpoint
from autopilot.core.modes.pilot_axes import DepthMode
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Poshold(DepthMode):
    """Forward and lateral move the held point at up to PILOT_SPEED (body frame), throttle the
    depth, yaw the heading; released, each axis brakes and holds where it stopped."""

    number = Mode.POSHOLD

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        super().__init__(ctx, start)
        acc = ctx.limits.acceleration
        self.x = AxisReference(start[0], ctx.pilot.speed, acc)
        self.y = AxisReference(start[1], ctx.pilot.speed, acc)

    def run(self, t: float, fix: NavFix) -> Setpoint:
        dt = self._dt(t)
        s, speed = self.ctx.pilot.sticks, self.ctx.pilot.speed
        psi, r, rd = self.heading.step(dt, s.yaw)
        if s.forward or s.lateral or self.x.rate or self.y.rate:
            c, sn = math.cos(psi), math.sin(psi)
            for axis in (self.x, self.y):
                axis.max_speed = axis.max_speed_neg = speed
            self.x.command_rate(speed * (c * s.forward - sn * s.lateral))
            self.y.command_rate(speed * (sn * s.forward + c * s.lateral))
        x, vx, ax = self.x.step(dt)
        y, vy, ay = self.y.step(dt)
        z, w, wd = self.depth.step(dt, s.throttle)
        return Setpoint(ReferenceSample(t, (x, y, z, psi), (vx, vy, w, r), (ax, ay, wd, rd)))
