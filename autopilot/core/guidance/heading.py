"""Heading planning: a target plus a decaying offset, turned within the yaw limits.

The target is either an absolute heading (CONDITION_YAW, or a waypoint's yaw) or the path's
direction; when the target changes, the offset from the old heading to the new target is
removed along the same kind of rest-to-rest profile, within what the yaw-rate and
yaw-acceleration limits leave after the target's own motion (a heading still turning is first
brought to the target's rate, smoothly). Offsets take the short way round, so turns across
+-pi are as smooth as any other.

Where no heading is set (no CONDITION_YAW, no waypoint yaw), WP_YAW_BEHAVIOR says what the
heading does on a leg, as ArduSub's get_default_auto_yaw_mode reads it: 0 never change yaw, 1
face the next waypoint (along the leg), 2 face the next waypoint except on RETURN_TO_LAUNCH
(the heading kept there). ArduSub's 3, face along the GPS course, is outside the range and
refused: the vehicle has no GPS and so no course over ground. A CONDITION_YAW heading holds
through the items after it whatever the parameter says (the paper's heading independent of the
path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import IntEnum
from typing import Protocol

from autopilot.core.guidance.paths import Traverse
from autopilot.core.guidance.profile import MIN_LENGTH, RestToRestProfile
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.parameters import declare
from auvlink.geo import wrap_angle


class WpYawBehavior(IntEnum):
    """WP_YAW_BEHAVIOR's values this vehicle flies (ArduSub's numbers)."""

    NEVER_CHANGE = 0
    NEXT_WAYPOINT = 1
    NEXT_WAYPOINT_EXCEPT_RTL = 2


WP_YAW_BEHAVIOR = declare(
    "WP_YAW_BEHAVIOR",
    WpYawBehavior.NEXT_WAYPOINT,
    0,
    2,
    "",
    "heading on a mission leg without a set heading: 0 never change, 1 face the next waypoint,"
    " 2 face the next waypoint except on RTL (ArduSub's 3, along the GPS course: no GPS here)",
    integer=True,
    field="wp_yaw_behavior",
    convert=WpYawBehavior,
)
"""Declared here, beside the heading planning that reads it; the commander owns its value (in
its mode context, which AUTO hands to guidance when it is entered)."""


class HeadingTarget(Protocol):
    """Where the heading should point: angle, rate and acceleration at a time, and bounds."""

    @property
    def max_rate(self) -> float: ...

    @property
    def max_acc(self) -> float: ...

    def at(self, t: float) -> tuple[float, float, float]: ...

    def steady(self, t: float) -> bool:
        """True where the target's acceleration is zero."""
        ...

    def phase_boundaries(self) -> tuple[float, ...]:
        """Times where the target's acceleration may change from zero to not."""
        ...


@dataclass(frozen=True)
class FixedHeading:
    """An absolute heading (rad)."""

    psi: float
    max_rate: float = 0.0
    max_acc: float = 0.0

    def at(self, t: float) -> tuple[float, float, float]:
        return self.psi, 0.0, 0.0

    def steady(self, t: float) -> bool:
        return True

    def phase_boundaries(self) -> tuple[float, ...]:
        return ()


@dataclass(frozen=True)
class PathHeading:
    """The direction of a traverse's path, following it as the reference moves along."""

    traverse: Traverse

    @property
    def max_rate(self) -> float:
        return abs(self._rate_per_metre) * self.traverse.profile.speed

    @property
    def max_acc(self) -> float:
        return abs(self._rate_per_metre) * self.traverse.profile.peak_acceleration

    @property
    def _rate_per_metre(self) -> float:
        return self._heading(0.0)[1]

    def _heading(self, s: float) -> tuple[float, float]:
        heading = self.traverse.path.heading(s)
        assert heading is not None, "a path heading is planned only for a path with a direction"
        return heading

    def at(self, t: float) -> tuple[float, float, float]:
        s, sd, sdd = self.traverse.progress(t)
        psi, k = self._heading(s)
        return psi, k * sd, k * sdd

    def steady(self, t: float) -> bool:
        return self.traverse.profile.steady(t - self.traverse.t0)

    def phase_boundaries(self) -> tuple[float, ...]:
        return tuple(self.traverse.t0 + b for b in self.traverse.profile.phase_boundaries())


@dataclass(frozen=True)
class HeadingPlan:
    """Heading = target + an offset that goes to zero from ``t0``.

    The offset first loses its rate ``brake_rate`` (the heading's rate relative to the target
    when the plan began) over ``brake`` s, along a raised cosine, then the rest of it is removed
    from rest to rest by ``turn``, the short way. Before ``t0`` the heading is ``previous``'s:
    a plan begins where the heading's acceleration is zero (``steady_after``), so that rate and
    acceleration stay continuous through the change.
    """

    target: HeadingTarget
    offset: float
    brake_rate: float
    brake: float
    remaining: float
    turn: RestToRestProfile
    t0: float
    previous: HeadingPlan | None = None

    @classmethod
    def onto(
        cls,
        target: HeadingTarget,
        psi: float,
        t: float,
        limits: MissionLimits,
        rate: float = 0.0,
        max_rate: float | None = None,
        previous: HeadingPlan | None = None,
    ) -> HeadingPlan:
        """Turn from heading ``psi`` (turning at ``rate``, not accelerating) at ``t`` onto
        ``target`` the short way, within the limits and ``max_rate`` (rad/s; the yaw-rate
        limit by default); ``previous`` flies the heading until ``t``."""
        target_psi, target_rate, _ = target.at(t)
        offset = wrap_angle(psi - target_psi)
        relative = rate - target_rate
        acc = max(limits.yaw_acceleration - target.max_acc, 1e-6)
        brake = 0.0
        if abs(relative) > MIN_LENGTH:
            acc_brake = min(acc, math.sqrt(limits.yaw_jerk * abs(relative) / 2.0))
            brake = math.pi * abs(relative) / (2.0 * acc_brake)
        remaining = wrap_angle(offset + relative * brake / 2.0)
        top = limits.yaw_rate if max_rate is None else min(max_rate, limits.yaw_rate)
        turn = RestToRestProfile.plan(
            abs(remaining), max(top - target.max_rate, 1e-6), acc, limits.yaw_jerk
        )
        if previous is not None and previous.previous is not None and t >= previous.t0:
            previous = replace(previous, previous=None)  # long over: no chain of plans
        return cls(target, offset, relative, brake, remaining, turn, t, previous)

    @property
    def t_end(self) -> float:
        return self.t0 + self.brake + self.turn.duration

    def steady_after(self, t: float) -> float:
        """The first time from ``t`` on when the heading's acceleration is zero."""
        if t < self.t0:
            return self.t0
        start = self.t0 + self.brake
        own = (self.t0, start, *(start + b for b in self.turn.phase_boundaries()))
        for candidate in sorted({t, *(b for b in own + self.target.phase_boundaries() if b > t)}):
            in_brake = self.t0 + 1e-9 < candidate < start - 1e-9
            if (
                not in_brake
                and self.turn.steady(candidate - start)
                and self.target.steady(candidate)
            ):
                return candidate
        return max(t, self.t_end)

    def at(self, t: float) -> tuple[float, float, float]:
        if self.previous is not None and t < self.t0:
            return self.previous.at(t)
        psi, rate, acc = self.target.at(t)
        tau = t - self.t0
        if 0.0 <= tau < self.brake:
            r, w = self.brake_rate, math.pi / self.brake
            return (
                wrap_angle(psi + self.offset + 0.5 * r * (tau + math.sin(w * tau) / w)),
                rate + 0.5 * r * (1.0 + math.cos(w * tau)),
                acc - 0.5 * r * w * math.sin(w * tau),
            )
        done, turn_rate, turn_acc = self.turn.at(tau - self.brake)
        sign = math.copysign(1.0, self.remaining)
        return (
            wrap_angle(psi + self.remaining - sign * done),
            rate - sign * turn_rate,
            acc - sign * turn_acc,
        )
