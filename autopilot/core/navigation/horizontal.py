"""Horizontal filter: north and east position and earth-frame velocity, one shared covariance.

Per axis, p' = v, v' = a + n_a, with a the IMU's body acceleration rotated by the estimated
heading. Every horizontal measurement here is isotropic (GPS and USBL position noise, the DVL
velocity rotated into the earth frame with equal noise on u and v, the heading's share bounded
by an isotropic term), and so is the process noise: the north and east covariances start equal
and stay equal, so one 2x2 covariance (three floats) and one gain serve both axes exactly.

    F(dt) = [[1, dt], [0, 1]],  Q(dt) = q_a [[dt^3/3, dt^2/2], [dt^2/2, dt]]

is the exact discretisation of white acceleration noise, so steps of any length compose:
the state is propagated every tick and the covariance only when it is needed (``sync``),
over the time since, for the same result at a fraction of the cost.
"""

from __future__ import annotations


class HorizontalFilter:
    """States xn, vn, xe, ve; covariance p00 (position), p01, p11 (velocity) of either axis."""

    __slots__ = ("xn", "vn", "xe", "ve", "p00", "p01", "p11", "tau")

    def __init__(self) -> None:
        self.reset(0.0, 0.0, 0.0, 0.0, 1.0, 1.0)

    def reset(self, xn: float, xe: float, vn: float, ve: float, var_p: float, var_v: float) -> None:
        self.xn, self.xe, self.vn, self.ve = xn, xe, vn, ve
        self.p00, self.p01, self.p11 = var_p, 0.0, var_v
        self.tau = 0.0

    def predict(self, an: float, ae: float, dt: float) -> None:
        """Propagate the state over dt with earth-frame accelerations (an, ae) held over it."""
        half = 0.5 * dt * dt
        self.xn += self.vn * dt + an * half
        self.xe += self.ve * dt + ae * half
        self.vn += an * dt
        self.ve += ae * dt
        self.tau += dt

    def sync(self, q_a: float) -> None:
        """Propagate the covariance over the time the state was propagated since the last sync."""
        dt = self.tau
        if dt == 0.0:
            return
        self.tau = 0.0
        p01, p11 = self.p01, self.p11
        q_dt = q_a * dt
        self.p00 += dt * (2.0 * p01 + dt * p11) + q_dt * dt * dt / 3.0
        self.p01 = p01 + dt * p11 + 0.5 * q_dt * dt
        self.p11 = p11 + q_dt

    def apply_position(self, en: float, ee: float, s: float) -> None:
        """Fold in position innovations (en, ee), each of variance s = p00 + R."""
        k0, k1 = self.p00 / s, self.p01 / s
        self.xn += k0 * en
        self.xe += k0 * ee
        self.vn += k1 * en
        self.ve += k1 * ee
        p00, p01 = self.p00, self.p01
        self.p00 = p00 - k0 * p00
        self.p01 = p01 - k0 * p01
        self.p11 -= k1 * p01

    def apply_velocity(self, en: float, ee: float, s: float) -> None:
        """Fold in earth-frame velocity innovations (en, ee), each of variance s = p11 + R."""
        k0, k1 = self.p01 / s, self.p11 / s
        self.xn += k0 * en
        self.xe += k0 * ee
        self.vn += k1 * en
        self.ve += k1 * ee
        p01, p11 = self.p01, self.p11
        self.p00 -= k0 * p01
        self.p01 = p01 - k0 * p11
        self.p11 = p11 - k1 * p11
