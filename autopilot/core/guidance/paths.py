"""The paths a mission's legs follow, and a path flown along a profile (ArduPilot's AC_WPNav).

Every leg is a path (a ``StraightLeg`` or a ``HelixLeg``) traversed from rest to rest with a
``RestToRestProfile``: position, velocity and acceleration are continuous and exactly each
other's derivatives (the controller uses them as feedforward), speed never exceeds the speed
in force and acceleration never exceeds the limit. Because each leg starts at rest where the
previous one ended, nothing ever steps into the observers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.core.geometry import ORIGIN3, Vec3
from autopilot.core.guidance.profile import RestToRestProfile
from auvlink.geo import wrap_angle

MIN_HEADING_LEG = 1.0
"""Legs shorter than this (m) horizontally keep the heading instead of turning to face them."""


@dataclass(frozen=True)
class PathPoint:
    """A point of a path at arc length s, with the first two derivatives with respect to s."""

    pos: Vec3
    tangent: Vec3
    curvature: Vec3


@dataclass(frozen=True)
class StraightLeg:
    """The segment from ``start`` to ``end`` (NED m)."""

    start: Vec3
    end: Vec3

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def at(self, s: float) -> PathPoint:
        n = self.length
        if n == 0.0:
            return PathPoint(self.start, ORIGIN3, ORIGIN3)
        (bx, by, bz), (ex, ey, ez) = self.start, self.end
        dx, dy, dz = (ex - bx) / n, (ey - by) / n, (ez - bz) / n
        return PathPoint((bx + dx * s, by + dy * s, bz + dz * s), (dx, dy, dz), ORIGIN3)

    def heading(self, s: float) -> tuple[float, float] | None:
        """Path direction (rad) and its rate per metre; None when too short to have one."""
        dx, dy = self.end[0] - self.start[0], self.end[1] - self.start[1]
        if math.hypot(dx, dy) < MIN_HEADING_LEG:
            return None
        return math.atan2(dy, dx), 0.0


@dataclass(frozen=True)
class HelixLeg:
    """``turns`` turns about ``centre`` at |radius|, clockwise seen from above if radius > 0.

    It starts at ``start_bearing`` (rad, from north) and ``start_depth`` and reaches
    ``end_depth`` linearly with the angle turned.
    """

    centre: tuple[float, float]
    radius: float
    turns: float
    start_bearing: float
    start_depth: float
    end_depth: float

    @property
    def arc(self) -> float:
        """Horizontal length: the circumference times the turns."""
        return 2.0 * math.pi * abs(self.radius) * self.turns

    @property
    def length(self) -> float:
        return math.hypot(self.arc, self.end_depth - self.start_depth)

    @property
    def _horizontal_share(self) -> float:
        return self.arc / self.length

    @property
    def curvature(self) -> float:
        """Magnitude of d2 pos / ds2: the centripetal acceleration per (m/s)^2 of speed."""
        return self._horizontal_share**2 / abs(self.radius)

    @property
    def turn_rate_per_metre(self) -> float:
        """Signed rate of the bearing from the centre per metre along the helix."""
        return math.copysign(self._horizontal_share / abs(self.radius), self.radius)

    def bearing_at(self, s: float) -> float:
        return self.start_bearing + self.turn_rate_per_metre * s

    def at(self, s: float) -> PathPoint:
        r = abs(self.radius)
        theta = self.bearing_at(s)
        c, sn = math.cos(theta), math.sin(theta)
        k = self.turn_rate_per_metre
        dz = (self.end_depth - self.start_depth) / self.length
        cx, cy = self.centre
        return PathPoint(
            (cx + r * c, cy + r * sn, self.start_depth + dz * s),
            (-r * k * sn, r * k * c, dz),
            (-r * k * k * c, -r * k * k * sn, 0.0),
        )

    def heading(self, s: float) -> tuple[float, float]:
        k = self.turn_rate_per_metre
        return wrap_angle(self.bearing_at(s) + math.copysign(math.pi / 2.0, k)), k


Path = StraightLeg | HelixLeg


@dataclass(frozen=True)
class Traverse:
    """A path flown along a profile from time ``t0``: the reference of x, y, z."""

    path: Path
    profile: RestToRestProfile
    t0: float

    @property
    def t_end(self) -> float:
        return self.t0 + self.profile.duration

    @property
    def end(self) -> Vec3:
        return self.path.at(self.profile.length).pos

    def progress(self, t: float) -> tuple[float, float, float]:
        return self.profile.at(t - self.t0)

    def sample(self, t: float) -> tuple[Vec3, Vec3, Vec3]:
        """Position, velocity and acceleration: p(s), p' s_dot, p'' s_dot^2 + p' s_ddot."""
        s, sd, sdd = self.progress(t)
        pt = self.path.at(s)
        (dx, dy, dz), (cx, cy, cz) = pt.tangent, pt.curvature
        vel = (dx * sd, dy * sd, dz * sd)
        acc = (cx * sd * sd + dx * sdd, cy * sd * sd + dy * sdd, cz * sd * sd + dz * sdd)
        return pt.pos, vel, acc


def at_rest(pos: Vec3, t: float) -> Traverse:
    """Staying at ``pos`` from ``t``: a traverse of no length."""
    return Traverse(StraightLeg(pos, pos), RestToRestProfile.plan(0.0, 1.0, 1.0, 1.0), t)
