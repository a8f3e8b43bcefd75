"""The speed profile of every move: from rest to rest along a raised-cosine S-curve.

The job of ArduPilot's AP_Math SCurve: distance, speed and acceleration over time within a
speed, acceleration and jerk limit, used for the legs of a path and for heading turns alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MIN_LENGTH = 1e-9
"""Moves shorter than this (m or rad) are not moves: the reference stays where it is."""


@dataclass(frozen=True)
class RestToRestProfile:
    """Distance along a path over time: from rest, up to ``speed``, back to rest at ``length``.

    The speed ramps are raised cosines, v(t) = V/2 (1 - cos(pi t / T_ramp)): acceleration is
    continuous (zero at both ends of each ramp), peaks at A = pi V / (2 T_ramp) and its
    derivative, the jerk, at 2 A^2 / V. A and V are the largest within the three limits; a
    leg too short to reach the speed peaks lower, and with a lower A on the shortest legs, so
    that small corrections are as gentle as long legs.
    """

    length: float
    speed: float
    ramp: float
    duration: float

    @classmethod
    def plan(
        cls, length: float, max_speed: float, max_acc: float, max_jerk: float
    ) -> RestToRestProfile:
        if length <= MIN_LENGTH:
            return cls(0.0, 0.0, 0.0, 0.0)
        acc = min(max_acc, math.sqrt(max_jerk * max_speed / 2.0))
        speed = max_speed
        if length < math.pi * speed * speed / (2.0 * acc):
            acc = min(acc, (max_jerk**2 * length / (2.0 * math.pi)) ** (1.0 / 3.0))
            speed = math.sqrt(2.0 * acc * length / math.pi)
        ramp = math.pi * speed / (2.0 * acc)
        cruise = length - speed * ramp
        return cls(length, speed, ramp, 2.0 * ramp + max(cruise, 0.0) / speed)

    @property
    def peak_acceleration(self) -> float:
        return math.pi * self.speed / (2.0 * self.ramp) if self.ramp > 0.0 else 0.0

    def at(self, tau: float) -> tuple[float, float, float]:
        """(distance, speed, acceleration) at ``tau`` s after the start."""
        if self.duration == 0.0 or tau <= 0.0:
            return 0.0, 0.0, 0.0
        if tau >= self.duration:
            return self.length, 0.0, 0.0
        if tau < self.ramp:
            return self._ramp_up(tau)
        rest = self.duration - tau
        if rest < self.ramp:
            s, v, a = self._ramp_up(rest)
            return self.length - s, v, -a
        return self.speed * (tau - self.ramp / 2.0), self.speed, 0.0

    def phase_boundaries(self) -> tuple[float, ...]:
        """Times (s after the start) where the acceleration may change from zero to not."""
        return (0.0, self.ramp, self.duration - self.ramp, self.duration)

    def steady(self, tau: float) -> bool:
        """True where the acceleration is zero: before, after, and while cruising."""
        eps = 1e-9
        return (
            tau <= eps
            or tau >= self.duration - eps
            or self.ramp - eps <= tau <= self.duration - self.ramp + eps
        )

    def _ramp_up(self, tau: float) -> tuple[float, float, float]:
        V, T = self.speed, self.ramp
        w = math.pi / T
        return (
            0.5 * V * (tau - math.sin(w * tau) / w),
            0.5 * V * (1.0 - math.cos(w * tau)),
            0.5 * V * w * math.sin(w * tau),
        )
