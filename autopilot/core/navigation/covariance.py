"""The covariance of a three-state filter, kept as its six distinct entries."""

from __future__ import annotations


class Covariance3:
    """P = [[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]] and its Kalman update."""

    __slots__ = ("p00", "p01", "p02", "p11", "p12", "p22")

    def set_diagonal(self, d0: float, d1: float, d2: float) -> None:
        self.p00, self.p11, self.p22 = d0, d1, d2
        self.p01 = self.p02 = self.p12 = 0.0

    def shrink(self, s: float, h0: float, h1: float, h2: float) -> tuple[float, float, float]:
        """P -= P H' H P / s for the column P H' = (h0, h1, h2); returns the gain P H' / s."""
        k0, k1, k2 = h0 / s, h1 / s, h2 / s
        self.p00 -= k0 * h0
        self.p01 -= k0 * h1
        self.p02 -= k0 * h2
        self.p11 -= k1 * h1
        self.p12 -= k1 * h2
        self.p22 -= k2 * h2
        return k0, k1, k2
