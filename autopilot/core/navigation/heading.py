"""Heading filter: heading psi, gyro bias b and compass offset c, in plain floats.

    psi(k+1) = psi(k) + (r_m - b) dt       b, c: random walks
    compass  m = psi + c + n_m

The error-state transition is F = [[1, -dt, 0], [0, 1, 0], [0, 0, 1]]; Q is the exact
discretisation of gyro white noise (density q_g) and the two random walks (q_b, q_c), so that
steps of any length compose (Van Loan 1978): the state is propagated every tick, the
covariance only when it is needed (``sync``), over the time since. The compass sees psi + c
only: the two are told apart by their process models and priors alone (docs/navigation.md).
Covariance is kept as its six distinct entries.
"""

from __future__ import annotations

import math

from autopilot.core.navigation.covariance import Covariance3
from auvlink.geo import wrap_angle

_TWO_PI = 2.0 * math.pi


class HeadingFilter(Covariance3):
    """The 3-state heading Kalman filter; ``predict`` each tick, ``innovation`` then ``apply``
    for a compass reading (the caller gates between the two)."""

    __slots__ = ("psi", "bias", "offset", "tau")

    def __init__(self) -> None:
        self.reset(0.0, 0.0, 0.0, 1.0, 1.0, 1.0)

    def reset(
        self, psi: float, bias: float, offset: float, var_psi: float, var_b: float, var_c: float
    ) -> None:
        self.psi, self.bias, self.offset = wrap_angle(psi), bias, offset
        self.set_diagonal(var_psi, var_b, var_c)
        self.tau = 0.0

    def predict(self, r: float, dt: float) -> None:
        """Integrate the gyro rate r over dt (the state only)."""
        psi = self.psi + (r - self.bias) * dt
        if psi > math.pi:
            psi -= _TWO_PI
        elif psi <= -math.pi:
            psi += _TWO_PI
        self.psi = psi
        self.tau += dt

    def sync(self, q_g: float, q_b: float, q_c: float) -> None:
        """Propagate the covariance over the time since the last sync; q_* are the gyro noise,
        bias walk and offset walk densities squared (per second)."""
        dt = self.tau
        if dt == 0.0:
            return
        self.tau = 0.0
        p01, p11, p12 = self.p01, self.p11, self.p12
        qb_dt = q_b * dt
        self.p00 += dt * (dt * p11 - 2.0 * p01) + q_g * dt + qb_dt * dt * dt / 3.0
        self.p01 = p01 - dt * p11 - 0.5 * qb_dt * dt
        self.p02 -= dt * p12
        self.p11 = p11 + qb_dt
        self.p22 += q_c * dt

    def innovation(self, m: float, var_m: float) -> tuple[float, float]:
        """(innovation, its variance) of a compass reading m with noise variance var_m; the
        covariance must be in sync."""
        e = wrap_angle(m - self.psi - self.offset)
        return e, self.p00 + 2.0 * self.p02 + self.p22 + var_m

    def apply(self, e: float, s: float) -> None:
        """Fold in the innovation e of variance s (Joseph-free form; P stays symmetric)."""
        p02 = self.p02
        k0, k1, k2 = self.shrink(s, self.p00 + p02, self.p01 + self.p12, p02 + self.p22)
        self.psi = wrap_angle(self.psi + k0 * e)
        self.bias += k1 * e
        self.offset += k2 * e
