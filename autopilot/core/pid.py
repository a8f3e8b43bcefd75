"""PID baseline of one axis with the same interface as LadrcAxis, for like-for-like comparison.

Tuned honestly to the same bandwidth: the law u = m (r'' + Kp e + Kd e' + Ki int e) with
m = 1/b0 puts the three closed-loop poles of the nominal double integrator at -wc (Kd = 3 wc,
Kp = 3 wc^2, Ki = wc^3). P and I act on the measured error; the velocity for the D term comes
from a second-order state filter (a Luenberger observer of the double integrator with poles at
-w0): the same information the ESO has, minus the disturbance state. The integrator stops
while the applied force differs from the requested one (conditional integration, the
anti-windup).
"""

from __future__ import annotations

import math

from autopilot.core.ladrc import AxisGains, AxisLaw, check_closed_loop
from auvlink.geo import wrap_angle


class PidAxis(AxisLaw):
    """One PID loop on a filtered position/velocity estimate."""

    def __init__(self, gains: AxisGains, h: float, angular: bool = False) -> None:
        check_closed_loop(gains.wc, h)
        self.h = h
        self.angular = angular
        self.integral = 0.0
        self._pos = self._vel = 0.0
        self._initialised = False
        self._u_req = 0.0
        self._err = 0.0
        self.retune(gains)

    @property
    def gains(self) -> AxisGains:
        return self._gains

    def retune(self, gains: AxisGains) -> None:
        check_closed_loop(gains.wc, self.h)
        wc = gains.wc
        self.kp, self.kd, self.ki = 3.0 * wc * wc, 3.0 * wc, wc**3
        beta = math.exp(-gains.w0 * self.h)
        self._l1 = 1.0 - beta * beta
        self._l2 = (1.0 - beta) ** 2 / self.h
        self._gains = gains

    def reset(self, y: float) -> None:
        self._pos, self._vel = y, 0.0
        self.integral = 0.0
        self._initialised = True

    def compute(self, y: float, r: float, rd: float, rdd: float) -> float:
        if not self._initialised:
            self.reset(y)
        e_meas = y - self._pos
        if self.angular:
            e_meas = wrap_angle(e_meas)
        self._pos += self._l1 * e_meas
        self._vel += self._l2 * e_meas
        e = r - y
        if self.angular:
            e = wrap_angle(e)
        self._err = e
        u0 = rdd + self.kp * e + self.kd * (rd - self._vel) + self.ki * self.integral
        self._u_req = u0 / self._gains.b0
        return self._u_req

    def applied(self, u: float) -> None:
        h = self.h
        if abs(u - self._u_req) <= 1e-9 * (1.0 + abs(self._u_req)):
            self.integral += self._err * h
        acc = self._gains.b0 * u
        self._pos += h * self._vel + 0.5 * h * h * acc
        self._vel += h * acc

    @property
    def estimate(self) -> tuple[float, float, float]:
        """(position, velocity, integral action as an acceleration) for the logs."""
        return self._pos, self._vel, self.ki * self.integral
