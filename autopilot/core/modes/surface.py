"""SURFACE (9): ascend to the surface; the pilot keeps horizontal control.

Depth goes to the surface at PILOT_SPEED_UP (with PILOT_ACCEL_Z) and is held there; the
heading is held (the yaw stick turns it); forward and lateral sticks are body forces, so with
neutral sticks the vehicle rises where the water takes it, as ArduSub's SURFACE does. It is
what MIS_END_ACTION 1 and FS_GCS_ENABLE 4 enter.
"""

from __future__ import annotations

from autopilot.core.modes import NAN, ModeContext, Setpoint
from autopilot.core.modes.pilot_axes import (
    SURFACE_DEPTH,
    HeadingMode,
    PilotDepth,
    body_forces,
)
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix


class Surface(HeadingMode):
    """Yaw turns the heading; forward and lateral are body forces (neutral: it rises where the
    water takes it); throttle is ignored."""

    number = Mode.SURFACE

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        super().__init__(ctx, start)
        self.depth = PilotDepth(start[2], ctx)
        self.depth.target(SURFACE_DEPTH)

    def run(self, t: float, fix: NavFix) -> Setpoint:
        dt = self._dt(t)
        s = self.ctx.pilot.sticks
        psi, r, rd = self.heading.step(dt, s.yaw)
        z, w, wd = self.depth.step(dt, 0.0)
        X, Y, _, _ = body_forces(self.ctx, s.forward, s.lateral, 0.0, 0.0)
        return Setpoint(
            ReferenceSample(t, (NAN, NAN, z, psi), (NAN, NAN, w, r), (NAN, NAN, wd, rd)),
            (X, Y, NAN, NAN),
        )
