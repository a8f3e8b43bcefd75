"""Reference trajectories: position, velocity and acceleration of the four axes at a time.

Every reference the loops track (the paper's spiral, a held pose, mission legs) is a
``Trajectory``: ``sample(t)`` returns a ``ReferenceSample``, so the controller's feedforward
(eq. 34) always has the derivatives it needs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from auvlink.records import NavFix

Axes = tuple[float, float, float, float]
ZERO: Axes = (0.0, 0.0, 0.0, 0.0)


class ReferenceSample:
    """Reference of x, y, z (NED, m) and psi (rad) with first and second time derivatives.

    Made on every control tick: a slotted class, not a dataclass (as VehicleState)."""

    __slots__ = ("t", "pos", "vel", "acc")

    def __init__(self, t: float, pos: Axes, vel: Axes = ZERO, acc: Axes = ZERO) -> None:
        self.t = t
        self.pos = pos
        self.vel = vel
        self.acc = acc


class Trajectory(Protocol):
    """A reference known in advance: a function of time only."""

    def sample(self, t: float) -> ReferenceSample: ...


class ReferenceSource(Protocol):
    """A reference that depends on where the vehicle is (guidance flying a mission)."""

    def reference(self, t: float, fix: NavFix) -> ReferenceSample: ...


def reference_of(
    source: Trajectory | ReferenceSource,
) -> Callable[[float, NavFix], ReferenceSample]:
    """The (t, fix) -> reference function of either kind of source."""
    if hasattr(source, "reference"):
        return source.reference
    sample = source.sample
    return lambda t, fix: sample(t)


@dataclass(frozen=True)
class HoldPose:
    """Station keeping at a fixed pose."""

    pose: Axes

    def sample(self, t: float) -> ReferenceSample:
        return ReferenceSample(t, self.pose)


@dataclass(frozen=True)
class PaperSpiral:
    """Eq. (36): x = R sin(w t), y = R cos(w t), z = c t, psi = const, from ``t0``.

    Defaults are the paper's: R = 10 m, w = 0.01 rad/s, a 1 m/s descent, heading pi/3.
    """

    radius: float = 10.0
    omega: float = 0.01
    descent_rate: float = 1.0
    heading: float = math.pi / 3.0
    t0: float = 0.0
    z0: float = 0.0

    def sample(self, t: float) -> ReferenceSample:
        tau = t - self.t0
        R, w = self.radius, self.omega
        s, c = math.sin(w * tau), math.cos(w * tau)
        return ReferenceSample(
            t,
            (R * s, R * c, self.z0 + self.descent_rate * tau, self.heading),
            (R * w * c, -R * w * s, self.descent_rate, 0.0),
            (-R * w * w * s, -R * w * w * c, 0.0, 0.0),
        )
