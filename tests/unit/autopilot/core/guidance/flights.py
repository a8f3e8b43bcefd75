"""Guidance flown by an ideal vehicle that sits on the reference: the helpers every guidance
test uses, and the checks of a consistent, limited reference.

The reference is checked as the controller uses it: velocity must be the derivative of position
and acceleration that of velocity (they are feedforward), everywhere including the switches
between legs, within the speed, acceleration and yaw limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from autopilot.core.guidance.executor import Guidance
from autopilot.core.guidance.reports import MissionReport, ReportKind
from autopilot.core.mission.items import (
    Mission,
)
from autopilot.core.mission.limits import MissionLimits
from auvlink.records import NavFix

LIMITS = MissionLimits(max_depth=300.0)


NAN = math.nan


DEG = math.pi / 180.0


@dataclass
class Flight:
    """The reference sampled every ``dt`` s while an ideal vehicle sits exactly on it."""

    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    events: list[MissionReport]
    guidance: Guidance

    def times(self, kind: ReportKind) -> dict[int, float]:
        return {e.seq: e.t for e in self.events if e.kind is kind}


def fly_ideal(
    mission: Mission,
    start: tuple[float, float, float, float],
    limits: MissionLimits = LIMITS,
    dt: float = 0.01,
    after: float = 5.0,
    max_time: float = 900.0,
) -> Flight:
    guidance = Guidance(mission, start, limits)
    fix = NavFix(0.0, *start)
    rows, events, t_end = [], [], max_time
    k = 0
    while k * dt <= t_end:
        t = k * dt
        ref = guidance.reference(t, fix)
        rows.append((t, *ref.pos, *ref.vel, *ref.acc))
        events += guidance.pop_reports()
        if guidance.finished and t_end == max_time:
            t_end = t + after
        fix = NavFix(t, *ref.pos)
        k += 1
    assert guidance.finished, "mission did not finish"
    a = np.array(rows)
    return Flight(a[:, 0], a[:, 1:5], a[:, 5:9], a[:, 9:13], events, guidance)


def run(guidance: Guidance, until: float, dt: float = 0.02) -> Flight:
    """``fly_ideal`` for missions that may never finish (LOITER_UNLIM, endless jumps)."""
    rows, events, fix = [], [], NavFix(0.0, *guidance._start_pose)
    for t in np.arange(0.0, until, dt):
        ref = guidance.reference(float(t), fix)
        rows.append((t, *ref.pos, *ref.vel, *ref.acc))
        events += guidance.pop_reports()
        fix = NavFix(float(t), *ref.pos)
    a = np.array(rows)
    return Flight(a[:, 0], a[:, 1:5], a[:, 5:9], a[:, 9:13], events, guidance)


def wrapped(d: np.ndarray) -> np.ndarray:
    return (d + np.pi) % (2 * np.pi) - np.pi


def central_difference(t: np.ndarray, y: np.ndarray, angular: bool = False) -> np.ndarray:
    d = y[2:] - y[:-2]
    if angular:
        d = wrapped(d)
    return d / (t[2:] - t[:-2])[:, None]


def assert_consistent_and_limited(f: Flight, limits: MissionLimits, max_speed: float) -> None:
    """Feedforward consistency (finite differences) and every limit, at every sample."""
    pos_rate = central_difference(f.t, f.pos[:, :3])
    yaw_rate = central_difference(f.t, f.pos[:, 3:], angular=True)
    vel_rate = central_difference(f.t, f.vel)
    np.testing.assert_allclose(pos_rate, f.vel[1:-1, :3], atol=1e-4)
    np.testing.assert_allclose(yaw_rate, f.vel[1:-1, 3:], atol=1e-4)
    # Where the jerk reverses (a profile ending as the next begins), the central difference
    # of velocity differs from the acceleration by up to jerk * dt / 2 although both are
    # exact: allow that, and no less than 2e-3.
    dt = float(np.diff(f.t).max())
    for axes, jerk in ((slice(0, 3), limits.jerk), (slice(3, 4), limits.yaw_jerk)):
        atol = max(2e-3, 1.05 * jerk * dt / 2)
        np.testing.assert_allclose(vel_rate[:, axes], f.acc[1:-1, axes], atol=atol)
    eps = 1e-9
    assert np.linalg.norm(f.vel[:, :3], axis=1).max() <= max_speed + eps
    assert np.linalg.norm(f.acc[:, :3], axis=1).max() <= limits.acceleration + eps
    assert np.abs(f.vel[:, 3]).max() <= limits.yaw_rate + eps
    assert np.abs(f.acc[:, 3]).max() <= limits.yaw_acceleration + eps
    assert np.all(f.pos[:, 3] > -np.pi) and np.all(f.pos[:, 3] <= np.pi)


def started_in_order(f: Flight) -> list[int]:
    return [e.seq for e in f.events if e.kind is ReportKind.ITEM_STARTED]


def texts(f: Flight, kind: ReportKind) -> list[str]:
    return [e.text for e in f.events if e.kind is kind]
