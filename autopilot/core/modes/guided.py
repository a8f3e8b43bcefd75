"""GUIDED (4): fly the targets a ground station or a script sends.

- A position (with a heading, or NaN to face along the leg) is flown as a mission leg by
  guidance: from rest to rest within the speed, acceleration and jerk limits. The same target
  sent again (scripts stream it at 1-20 Hz) goes on with the move instead of restarting it.
- A velocity (with a heading or a yaw rate) is followed within the limits until it is not
  renewed for ``VELOCITY_TIMEOUT_S`` of the sender's clock, then the vehicle brakes and holds:
  a script that dies does not send the vehicle on forever (ArduPilot does the same).
- A position with a velocity is a moving target: the reference chases it with the velocity
  as feedforward.
- A depth alone (or a heading alone) moves that axis and holds the others.
Entering GUIDED holds the pose it was entered at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.core.axis_reference import AxisReference
from autopilot.core.geometry import Vec3
from autopilot.core.guidance.executor import Guidance
from autopilot.core.mission.items import ChangeSpeed, Mission, Waypoint
from autopilot.core.modes import ModeContext, Setpoint
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix

VELOCITY_TIMEOUT_S = 3.0
"""A velocity target not renewed for this long (sender's clock) is dropped: brake, hold."""
SAME_POSITION_M = 0.01
SAME_HEADING_RAD = 1e-3


@dataclass(frozen=True)
class GuidedTarget:
    """What a GUIDED message asks for, in local NED; None where it asks nothing."""

    position: Vec3 | None = None
    velocity: Vec3 | None = None
    yaw: float | None = None
    """Heading to hold, rad (NaN or None: along a position leg, or kept)."""
    yaw_rate: float | None = None
    depth: float | None = None
    """A depth alone: x, y and heading held."""
    speed: float | None = None
    """Speed along a position leg, m/s (None: the cruise speed)."""


class Guided:
    """None: the targets a ground station or a script sends fly every axis."""

    number = Mode.GUIDED

    def __init__(self, ctx: ModeContext, start: Axes) -> None:
        self.ctx = ctx
        self._leg: Guidance | None = None
        self._leg_target: Waypoint | None = None
        self._axes = self._axes_at(start, (0.0, 0.0, 0.0, 0.0))
        self._velocity_until: float | None = None
        """The sender's time when an unrenewed velocity (or yaw rate) target expires."""
        self._last: ReferenceSample | None = None

    def _axes_at(self, pos: Axes, vel: Axes) -> list[AxisReference]:
        lim = self.ctx.limits
        axes = [
            AxisReference(pos[i], lim.max_speed, lim.acceleration, vel=vel[i]) for i in range(3)
        ]
        axes[2].bounds = (0.0, lim.max_depth)
        axes.append(
            AxisReference(pos[3], lim.yaw_rate, lim.yaw_acceleration, wrap=True, vel=vel[3])
        )
        return axes

    def _from_here(self) -> None:
        """Axis references starting where the reference is now, moving as it moves."""
        if self._leg is not None and self._last is not None:
            self._axes = self._axes_at(self._last.pos, self._last.vel)
        self._leg = self._leg_target = None

    def fly(self, target: GuidedTarget, now: float) -> None:
        """Take a checked target; ``now`` is the sender's clock (the velocity timeout's)."""
        if target.position is not None and target.velocity is None:
            yaw = math.nan if target.yaw is None else target.yaw
            radius = self.ctx.limits.acceptance_radius
            self._fly_leg(Waypoint(1, target.position, 0.0, radius, yaw), target.speed)
            return
        self._from_here()
        x, y, z, psi = self._axes
        if target.position is not None:
            for axis, p, v in zip((x, y, z), target.position, target.velocity, strict=True):
                axis.command_target(p, v)
        elif target.velocity is not None:
            for axis, v in zip((x, y, z), target.velocity, strict=True):
                axis.command_rate(v)
            self._velocity_until = now + VELOCITY_TIMEOUT_S
        if target.depth is not None:
            z.command_target(target.depth)
        if target.yaw is not None and math.isfinite(target.yaw):
            psi.command_target(target.yaw)
        elif target.yaw_rate is not None:
            psi.command_rate(target.yaw_rate)
            self._velocity_until = now + VELOCITY_TIMEOUT_S

    def heading_target(self, psi: float) -> None:
        self._from_here()
        self._axes[3].command_target(psi)

    def depth_target(self, z: float) -> None:
        self._from_here()
        self._axes[2].command_target(z)

    def _fly_leg(self, target: Waypoint, speed: float | None) -> None:
        if self._leg is not None and _same(self._leg_target, target):
            return  # sent again: the move goes on
        start = self._last.pos if self._last is not None else tuple(a.pos for a in self._axes)
        items = (ChangeSpeed(0, speed), target)  # speed None: the cruise speed
        self._leg = Guidance(Mission(items), start, self.ctx.limits)
        self._leg_target = target

    def run(self, t: float, fix: NavFix, now: float | None = None) -> Setpoint:
        if self._leg is not None:
            ref = self._leg.reference(t, fix)
            self._leg.pop_reports()
        else:
            clock = t if now is None else now
            if self._velocity_until is not None and clock > self._velocity_until:
                self._velocity_until = None  # not renewed: brake and hold
                for axis in self._axes:
                    if axis.target is None:
                        axis.hold()
            dt = 0.0 if self._last is None else t - self._last.t
            samples = [axis.step(dt) for axis in self._axes]
            ref = ReferenceSample(
                t,
                tuple(s[0] for s in samples),
                tuple(s[1] for s in samples),
                tuple(s[2] for s in samples),
            )
        self._last = ref
        return Setpoint(ref)


def _same(a: Waypoint | None, b: Waypoint) -> bool:
    """The same GUIDED target, to a centimetre and a milliradian (NaN yaw equals NaN yaw)."""
    if a is None:
        return False
    if max(abs(p - q) for p, q in zip(a.position, b.position, strict=True)) > SAME_POSITION_M:
        return False
    if math.isnan(a.yaw) or math.isnan(b.yaw):
        return math.isnan(a.yaw) and math.isnan(b.yaw)
    return abs(a.yaw - b.yaw) <= SAME_HEADING_RAD
