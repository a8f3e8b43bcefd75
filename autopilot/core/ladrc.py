"""Linear ADRC of one axis: the extended state observer plus a PD law on its estimate (eq. 34).

    u0 = r'' + Kp (r - z1) + Kd (r' - z2),   u = (u0 - z3) / b0

Gao's bandwidth tuning leaves two numbers per axis: the closed-loop bandwidth wc (Kp = wc^2,
Kd = 2 wc, a double pole at -wc, eq. 35) and the observer bandwidth w0 (all poles at -w0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from autopilot.core.observer import ExtendedStateObserver, ObserverConfigError
from auvlink.geo import wrap_angle


@dataclass(frozen=True)
class AxisGains:
    """Tuning of one axis: closed-loop bandwidth wc, observer bandwidth w0 (rad/s), b0 = 1/m."""

    wc: float
    w0: float
    b0: float


def pd_gains(wc: float) -> tuple[float, float]:
    """Kp, Kd that put both closed-loop poles at -wc."""
    return wc * wc, 2.0 * wc


def check_closed_loop(wc: float, h: float) -> None:
    """Refuse a wc whose sampled PD loop is unstable: |eig| of the ZOH double integrator < 1."""
    if not isinstance(wc, int | float) or not math.isfinite(wc) or wc <= 0.0:
        raise ObserverConfigError(f"closed-loop bandwidth wc must be positive, got {wc!r}")
    kp, kd = pd_gains(wc)
    a = np.array([[1.0 - kp * h * h / 2.0, h - kd * h * h / 2.0], [-kp * h, 1.0 - kd * h]])
    radius = max(abs(np.linalg.eigvals(a)))
    if radius >= 1.0:
        raise ObserverConfigError(
            f"closed-loop bandwidth wc={wc:g} rad/s is unstable at h={h:g} s "
            f"(sampled poles at |z|={radius:.3f}); lower wc or raise the control rate"
        )


class AxisLaw:
    """What the controller needs of one axis loop (LadrcAxis and PidAxis are one). A base
    class, not a Protocol: compiled, the controller calls its methods natively on unboxed
    floats, where a Protocol's are Python calls."""

    @property
    def gains(self) -> AxisGains:
        raise NotImplementedError

    def compute(self, y: float, r: float, rd: float, rdd: float) -> float:
        """Correct on the measurement ``y``; the force that tracks r, r', r''."""
        raise NotImplementedError

    def applied(self, u: float) -> None:
        """The force really applied over this sample."""
        raise NotImplementedError

    def reset(self, y: float) -> None:
        raise NotImplementedError

    def retune(self, gains: AxisGains) -> None:
        raise NotImplementedError

    @property
    def estimate(self) -> tuple[float, float, float]:
        raise NotImplementedError


class LadrcAxis(AxisLaw):
    """One LADRC loop. ``compute`` corrects and returns the force; ``applied`` then predicts."""

    def __init__(self, gains: AxisGains, h: float, angular: bool = False) -> None:
        check_closed_loop(gains.wc, h)
        self.h = h
        self.angular = angular
        self.eso = ExtendedStateObserver(gains.w0, gains.b0, h, angular)
        self._gains = gains
        self.kp, self.kd = pd_gains(gains.wc)

    @property
    def gains(self) -> AxisGains:
        return self._gains

    def retune(self, gains: AxisGains) -> None:
        """Change wc, w0 or b0 while running; the observer state carries over (bumpless)."""
        check_closed_loop(gains.wc, self.h)
        self.eso.set_bandwidth(gains.w0)
        self.eso.set_b0(gains.b0)
        self.kp, self.kd = pd_gains(gains.wc)
        self._gains = gains

    def reset(self, y: float) -> None:
        self.eso.reset(y)

    def compute(self, y: float, r: float, rd: float, rdd: float) -> float:
        z1, z2, z3 = self.eso.correct(y)
        e = r - z1
        if self.angular:
            e = wrap_angle(e)
        u0 = rdd + self.kp * e + self.kd * (rd - z2)
        return (u0 - z3) / self._gains.b0

    def applied(self, u: float) -> None:
        self.eso.predict(u)

    @property
    def estimate(self) -> tuple[float, float, float]:
        """(position, velocity, total disturbance) after the last correction."""
        e = self.eso
        return e.z1, e.z2, e.z3
