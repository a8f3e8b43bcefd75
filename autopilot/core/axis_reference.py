"""One axis' reference under a pilot's rates and a script's targets.

The pilot modes and GUIDED's velocity targets move a reference one axis at a time: at a
commanded rate (a stick, a velocity target) or to a target position (a depth or heading
target, a held point), never faster than a speed and never accelerating harder than an
acceleration limit, so the loops always get a reference whose velocity and acceleration are
its own derivatives (the feedforward of eq. 34) and the thrusters are not asked for steps.

A target is approached on the braking curve of the acceleration limit (the square-root
controller of ArduPilot's position control): the speed toward the target is
``min(speed, sqrt(2 a |e|))``, linear in the error near it, so the reference arrives without
overshoot. A moving target (a position with a velocity) is tracked with its velocity as
feedforward. ``wrap`` makes the axis an angle: errors take the short way round. ``bounds``
keep it within a range (depth between the surface and the vehicle's limit): the reference
stops at a bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auvlink.geo import wrap_angle

LINEAR_GAIN = 1.0
"""1/s: near the target the speed toward it is this times the error (the braking curve's
linear part, where sqrt(2 a e) would be too steep to follow)."""


@dataclass
class AxisReference:
    """Position, velocity and acceleration of one axis, advanced by ``step``."""

    pos: float
    max_speed: float
    """Fastest speed in the positive direction (and in both, unless ``max_speed_neg``)."""
    max_acc: float
    max_speed_neg: float | None = None
    """Fastest speed in the negative direction (ascent, for depth), if not ``max_speed``."""
    wrap: bool = False
    bounds: tuple[float, float] | None = None
    vel: float = 0.0
    acc: float = 0.0
    target: float | None = None
    """Where the reference goes; None: it follows ``rate``."""
    target_vel: float = 0.0
    """The target's own velocity (a moving target), fed forward."""
    rate: float = 0.0
    """The commanded velocity while there is no target."""

    def __post_init__(self) -> None:
        if self.max_speed_neg is None:
            self.max_speed_neg = self.max_speed
        if not (math.isfinite(self.pos) and min(self.max_speed, self.max_speed_neg) > 0.0):
            raise ValueError("an axis reference needs a finite position and positive speeds")
        if not self.max_acc > 0.0:
            raise ValueError("an axis reference needs a positive acceleration limit")
        self.pos = self._bounded(self.pos)

    def command_rate(self, rate: float) -> None:
        """Move at ``rate`` (clamped to the speed) from now on; any target is dropped."""
        self.target = None
        self.rate = self._speed_clamped(rate)

    def command_target(self, target: float, velocity: float = 0.0) -> None:
        """Go to ``target`` (moving at ``velocity``), then stay with it."""
        self.target = wrap_angle(target) if self.wrap else self._bounded(target)
        self.target_vel = velocity

    def hold(self) -> None:
        """Stop where the braking takes the reference, and stay there."""
        self.command_rate(0.0)

    def step(self, dt: float) -> tuple[float, float, float]:
        """Advance by ``dt`` seconds; the new (position, velocity, acceleration)."""
        if dt <= 0.0 or (self.target is None and self.rate == 0.0 and self.vel == 0.0):
            self.acc = 0.0 if dt > 0.0 else self.acc  # at rest, nothing asked: it stays
            return self.pos, self.vel, self.acc
        if self.target is not None:
            self.target += self.target_vel * dt
            self.target = wrap_angle(self.target) if self.wrap else self._bounded(self.target)
            wanted = self.target_vel + self._toward(self._error())
        else:
            wanted = self.rate
        wanted = self._speed_clamped(wanted)
        acc = max(-self.max_acc, min(self.max_acc, (wanted - self.vel) / dt))
        pos = self.pos + self.vel * dt + 0.5 * acc * dt * dt
        vel = self.vel + acc * dt
        if self.wrap:
            pos = wrap_angle(pos)
        elif self.bounds is not None and not self.bounds[0] <= pos <= self.bounds[1]:
            pos, vel, acc = self._bounded(pos), 0.0, 0.0  # stopped at the bound
        self.pos, self.vel, self.acc = pos, vel, acc
        return self.pos, self.vel, self.acc

    def _speed_clamped(self, v: float) -> float:
        return max(-self.max_speed_neg, min(self.max_speed, v))

    def _bounded(self, p: float) -> float:
        if self.bounds is None:
            return p
        return max(self.bounds[0], min(self.bounds[1], p))

    def _error(self) -> float:
        e = self.target - self.pos
        return wrap_angle(e) if self.wrap else e

    def _toward(self, e: float) -> float:
        """The speed toward the target on the braking curve of ``max_acc``."""
        knee = self.max_acc / (LINEAR_GAIN * LINEAR_GAIN)
        if abs(e) <= knee:
            return LINEAR_GAIN * e
        return math.copysign(math.sqrt(2.0 * self.max_acc * (abs(e) - knee / 2.0)), e)
