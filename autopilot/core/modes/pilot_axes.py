"""The axes a pilot moves with the sticks in the stabilised modes: heading and depth.

The yaw stick turns the heading at up to PILOT_YAW_RATE; released, the heading stops where
its reference brakes to and is held there, so nothing springs back. The throttle stick moves
the depth target at PILOT_SPEED_UP / PILOT_SPEED_DN with PILOT_ACCEL_Z, between the surface
and the vehicle's depth limit; released, the depth is held. A script's heading or depth
target (SET_ATTITUDE_TARGET, SET_POSITION_TARGET_GLOBAL_INT) is flown to until a stick moves.
"""

from __future__ import annotations

from autopilot.core.axis_reference import AxisReference
from autopilot.core.modes import ModeContext
from autopilot.core.trajectory import Axes

SURFACE_DEPTH = 0.0


class PilotHeading:
    """Heading under the yaw stick."""

    def __init__(self, psi: float, ctx: ModeContext) -> None:
        self.ctx = ctx
        self.ref = AxisReference(psi, ctx.pilot.yaw_rate, ctx.limits.yaw_acceleration, wrap=True)

    def target(self, psi: float) -> None:
        self.ref.command_target(psi)

    def step(self, dt: float, stick: float) -> tuple[float, float, float]:
        ref, pilot = self.ref, self.ctx.pilot
        if stick != 0.0:
            ref.max_speed = ref.max_speed_neg = pilot.yaw_rate
            ref.command_rate(stick * pilot.yaw_rate)
        elif ref.target is None and ref.rate != 0.0:
            ref.command_rate(0.0)  # released: brake and hold where it stops
        return ref.step(dt)


class PilotDepth:
    """Depth under the throttle stick (up above neutral)."""

    def __init__(self, z: float, ctx: ModeContext) -> None:
        self.ctx = ctx
        pilot = ctx.pilot
        self.ref = AxisReference(
            z,
            pilot.speed_down,
            pilot.accel_z,
            max_speed_neg=pilot.speed_up,
            bounds=(SURFACE_DEPTH, ctx.limits.max_depth),
        )

    def target(self, depth: float) -> None:
        self.ref.command_target(depth)

    def step(self, dt: float, stick: float) -> tuple[float, float, float]:
        ref, pilot = self.ref, self.ctx.pilot
        if stick != 0.0 or ref.target is not None:
            ref.max_speed, ref.max_speed_neg, ref.max_acc = (
                pilot.speed_down,
                pilot.speed_up,
                pilot.accel_z,
            )
        if stick != 0.0:
            ref.command_rate(-stick * (pilot.speed_up if stick > 0.0 else pilot.speed_down))
        elif ref.target is None and ref.rate != 0.0:
            ref.command_rate(0.0)  # released: brake and hold where it stops
        return ref.step(dt)


class HeadingMode:
    """A mode whose heading is under the yaw stick (and a script's heading target)."""

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        self.ctx = ctx
        self.heading = PilotHeading(start[3], ctx)
        self._t: float | None = None

    def heading_target(self, psi: float) -> None:
        self.heading.target(psi)

    def _dt(self, t: float) -> float:
        """Seconds since the last tick (0 at the first)."""
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        return dt


class DepthMode(HeadingMode):
    """A mode that also holds depth, moved by the throttle stick or a depth target."""

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        super().__init__(ctx, start)
        self.depth = PilotDepth(start[2], ctx)

    def depth_target(self, z: float) -> None:
        self.depth.target(z)


def body_forces(ctx: ModeContext, forward: float, lateral: float, throttle: float, yaw: float):
    """Full sticks as the largest forces the thrusters give: X, Y, Z (down), N."""
    cx, cy, cz, cn = ctx.capacity
    return (forward * cx, lateral * cy, -throttle * cz, yaw * cn)
