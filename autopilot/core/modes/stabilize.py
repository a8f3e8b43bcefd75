"""STABILIZE (0): the heading is held by the yaw loop; the yaw stick turns it at a rate.

ArduSub's STABILIZE levels roll and pitch and holds heading; in 4 DOF there is no roll or
pitch to level, so it is heading hold. Forward, lateral and throttle sticks are body forces,
as in MANUAL. SET_ATTITUDE_TARGET sets the heading to hold (roll and pitch are ignored).
"""

from __future__ import annotations

from autopilot.core.modes import NAN, Setpoint
from autopilot.core.modes.pilot_axes import HeadingMode, body_forces
from autopilot.core.trajectory import ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Stabilize(HeadingMode):
    """Yaw turns the heading at up to PILOT_YAW_RATE (released, it is held); forward, lateral
    and throttle are body forces."""

    number = Mode.STABILIZE

    def run(self, t: float, fix: NavFix) -> Setpoint:
        dt = self._dt(t)
        s = self.ctx.pilot.sticks
        psi, r, rd = self.heading.step(dt, s.yaw)
        X, Y, Z, _ = body_forces(self.ctx, s.forward, s.lateral, s.throttle, 0.0)
        return Setpoint(
            ReferenceSample(t, (NAN, NAN, NAN, psi), (NAN, NAN, NAN, r), (NAN, NAN, NAN, rd)),
            (X, Y, Z, NAN),
        )
