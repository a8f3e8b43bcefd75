"""Vertical filter: depth z, vertical velocity w and the heave accelerometer's bias b.

With roll = pitch = 0 the body's w is the earth's vertical velocity, so this axis is exactly
decoupled from the others.

    z' = w,  w' = a_m - b + n_a,  b' = n_b

F(dt) = [[1, dt, -dt^2/2], [0, 1, -dt], [0, 0, 1]]; Q(dt) is the exact discretisation of the
white acceleration noise (q_a) and of the bias random walk (q_b), so steps of any length
compose: the state is propagated every tick, the covariance only when it is needed (``sync``),
over the time since.
Measurements: pressure depth and the USBL's z (H = [1, 0, 0]), the DVL's w (H = [0, 1, 0]).
"""

from __future__ import annotations

import math

from autopilot.core.navigation.covariance import Covariance3


class VerticalFilter(Covariance3):
    """The 3-state depth filter; covariance as its six distinct entries."""

    __slots__ = ("z", "w", "bias", "tau", "_q", "_q_key")

    def __init__(self) -> None:
        self._q_key = (math.nan, math.nan, math.nan)
        self._q = (0.0,) * 6
        self.reset(0.0, 0.0, 0.0, 1.0, 1.0, 1.0)

    def reset(
        self, z: float, w: float, bias: float, var_z: float, var_w: float, var_b: float
    ) -> None:
        self.z, self.w, self.bias = z, w, bias
        self.set_diagonal(var_z, var_w, var_b)
        self.tau = 0.0

    def predict(self, a: float, dt: float) -> None:
        """Propagate the state over dt with the heave acceleration a held over it."""
        acc = a - self.bias
        self.z += (self.w + 0.5 * acc * dt) * dt
        self.w += acc * dt
        self.tau += dt

    def sync(self, q_a: float, q_b: float) -> None:
        """Propagate the covariance over the time the state was propagated since the last sync."""
        dt = self.tau
        if dt == 0.0:
            return
        self.tau = 0.0
        if dt != self._q_key[0] or q_a != self._q_key[1] or q_b != self._q_key[2]:
            self._discretise(dt, q_a, q_b)
        q00, q01, q02, q11, q12, q22 = self._q
        c = -0.5 * dt * dt
        p00, p01, p02 = self.p00, self.p01, self.p02
        p11, p12, p22 = self.p11, self.p12, self.p22
        r00 = p00 + dt * p01 + c * p02
        r01 = p01 + dt * p11 + c * p12
        r02 = p02 + dt * p12 + c * p22
        r11 = p11 - dt * p12
        r12 = p12 - dt * p22
        self.p00 = r00 + dt * r01 + c * r02 + q00
        self.p01 = r01 - dt * r02 + q01
        self.p02 = r02 + q02
        self.p11 = r11 - dt * r12 + q11
        self.p12 = r12 + q12
        self.p22 = p22 + q22

    def _discretise(self, dt: float, q_a: float, q_b: float) -> None:
        """Q(dt), kept for the next sync over the same time (every tick's, mostly)."""
        dt2 = dt * dt
        qa, qb = q_a * dt, q_b * dt
        self._q = (
            qa * dt2 / 3.0 + qb * dt2 * dt2 / 20.0,
            0.5 * qa * dt + qb * dt2 * dt / 8.0,
            -qb * dt2 / 6.0,
            qa + qb * dt2 / 3.0,
            -0.5 * qb * dt,
            qb,
        )
        self._q_key = (dt, q_a, q_b)

    def apply_depth(self, e: float, s: float) -> None:
        """Fold in a depth innovation e of variance s = p00 + R."""
        self._fold(e, self.shrink(s, self.p00, self.p01, self.p02))

    def apply_velocity(self, e: float, s: float) -> None:
        """Fold in a vertical-velocity innovation e of variance s = p11 + R."""
        self._fold(e, self.shrink(s, self.p01, self.p11, self.p12))

    def _fold(self, e: float, gain: tuple[float, float, float]) -> None:
        k0, k1, k2 = gain
        self.z += k0 * e
        self.w += k1 * e
        self.bias += k2 * e
