"""ALT_HOLD (2): STABILIZE plus depth held by the heave loop.

The throttle stick moves the depth target at the pilot speeds (PILOT_SPEED_UP, _DN, with
PILOT_ACCEL_Z); released, the depth is held. Forward and lateral sticks are body forces. A
SET_POSITION_TARGET_GLOBAL_INT that sets only z sets the depth target, and SET_ATTITUDE_TARGET
the heading, as ArduSub's documented scripts do.
"""

from __future__ import annotations

from autopilot.core.modes import NAN, Setpoint
from autopilot.core.modes.pilot_axes import DepthMode, body_forces
from autopilot.core.trajectory import ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class AltHold(DepthMode):
    """Yaw turns the heading as in STABILIZE, throttle moves the depth target at PILOT_SPEED_UP /
    PILOT_SPEED_DN (released, both are held); forward and lateral are body forces."""

    number = Mode.ALT_HOLD

    def run(self, t: float, fix: NavFix) -> Setpoint:
        dt = self._dt(t)
        s = self.ctx.pilot.sticks
        psi, r, rd = self.heading.step(dt, s.yaw)
        z, w, wd = self.depth.step(dt, s.throttle)
        X, Y, _, _ = body_forces(self.ctx, s.forward, s.lateral, 0.0, 0.0)
        return Setpoint(
            ReferenceSample(t, (NAN, NAN, z, psi), (NAN, NAN, w, r), (NAN, NAN, wd, rd)),
            (X, Y, NAN, NAN),
        )
