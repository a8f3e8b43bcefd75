"""STABILIZE (0): the heading is held by the yaw loop; the yaw stick turns it at a rate.

ArduSub's STABILIZE levels roll and pitch and holds heading; in 4 DOF there is no roll or
pitch to level, so it is heading hold. Forward, lateral and throttle sticks are body forces,
as in MANUAL. SET_ATTITUDE_TARGET sets the heading to hold (roll and pitch are ignored).
"""

from __future__ import annotations

from autopilot.core.modes import NAN, ModeContext, Setpoint
from autopilot.core.modes.pilot_axes import PilotHeading, body_forces
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Stabilize:
    number = Mode.STABILIZE

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        self.ctx = ctx
        self.heading = PilotHeading(start[3], ctx)
        self._t: float | None = None

    def heading_target(self, psi: float) -> None:
        self.heading.target(psi)

    def run(self, t: float, fix: NavFix) -> Setpoint:
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        s = self.ctx.pilot.sticks
        psi, r, rd = self.heading.step(dt, s.yaw)
        X, Y, Z, _ = body_forces(self.ctx, s.forward, s.lateral, s.throttle, 0.0)
        return Setpoint(
            ReferenceSample(t, (NAN, NAN, NAN, psi), (NAN, NAN, NAN, r), (NAN, NAN, NAN, rd)),
            (X, Y, Z, NAN),
        )
