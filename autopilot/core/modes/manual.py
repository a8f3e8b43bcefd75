"""MANUAL (19): the sticks are body forces and the yaw moment; no loop holds anything.

A full stick asks for the largest force the thrusters give on that axis, times the joystick
gain already in the sticks. Neutral sticks are zero thrust. The observers keep tracking the
vehicle, so a switch to a stabilised mode starts from where it is.
"""

from __future__ import annotations

from autopilot.core.modes import FREE, ModeContext, Setpoint
from autopilot.core.modes.pilot_axes import body_forces
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Manual:
    """Forward, lateral and throttle are body forces, yaw the yaw moment (a full stick: the largest
    the thrusters give on that axis, times the joystick gain); neutral is zero thrust."""

    number = Mode.MANUAL

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        self.ctx = ctx

    def run(self, t: float, fix: NavFix) -> Setpoint:
        s = self.ctx.pilot.sticks
        forces = body_forces(self.ctx, s.forward, s.lateral, s.throttle, s.yaw)
        return Setpoint(ReferenceSample(t, FREE, FREE, FREE), forces)
