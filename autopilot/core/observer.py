"""Discrete linear extended state observer (third order), the ZOH-exact "current" form.

For one axis modelled as y'' = f + b0 u, the observer tracks z = (y, y', f). The discretisation
is exact for a zero-order-held input (Miklosovic, Radke and Gao, ACC 2006): with h the sample
time and beta = exp(-w0 h) all three observer poles sit at beta, for any w0 h, where a forward
Euler observer goes unstable near w0 h = 0.7. Each sample is used the moment it arrives
("current" estimator): correct with y(k), compute u(k) from the corrected state, then predict
with the u(k) actually applied, which is what keeps a saturated loop from winding up.
"""

from __future__ import annotations

import math

import numpy as np

from auvlink.geo import wrap_angle


class ObserverConfigError(ValueError):
    """An observer gain, b0 or sample time that cannot work; the message names it."""


class ExtendedStateObserver:
    """Third-order LESO of one axis, bandwidth-parameterised.

    ``angular`` axes (yaw) wrap the innovation to (-pi, pi], so the estimate follows the
    heading continuously across +-pi while the measurement jumps.
    """

    def __init__(self, w0: float, b0: float, h: float, angular: bool = False) -> None:
        _check_positive("sample time h", h)
        self.h = h
        self.angular = angular
        self.z1 = self.z2 = self.z3 = 0.0
        self._p1 = self._p2 = self._p3 = 0.0
        self._initialised = False
        self._b0 = 0.0
        self._u_last = 0.0
        self.set_b0(b0)
        self.set_bandwidth(w0)

    @property
    def w0(self) -> float:
        return self._w0

    @property
    def b0(self) -> float:
        return self._b0

    def set_bandwidth(self, w0: float) -> None:
        """Retune the observer; the estimate is kept, so the change is bumpless."""
        _check_positive("observer bandwidth w0", w0)
        if w0 * self.h >= math.pi:
            raise ObserverConfigError(
                f"observer bandwidth w0={w0:g} rad/s is beyond the sample rate: w0*h must be "
                f"below pi (w0 < {math.pi / self.h:.1f} rad/s at h={self.h:g} s)"
            )
        h = self.h
        beta = math.exp(-w0 * h)
        self._w0 = w0
        self.beta = beta
        self.l1 = 1.0 - beta**3
        self.l2 = (1.5 / h) * (1.0 - beta) ** 2 * (1.0 + beta)
        self.l3 = (1.0 - beta) ** 3 / (h * h)

    def set_b0(self, b0: float) -> None:
        """Change the input gain bumplessly: z3 is moved so that z3 + b0 u stays the same."""
        _check_positive("input gain b0", b0)
        if self._initialised:
            delta = (self._b0 - b0) * self._u_last
            self.z3 += delta
            self._p3 += delta
        self._b0 = b0

    def reset(self, y: float, ydot: float = 0.0, f: float = 0.0) -> None:
        """Start the estimate at a known state (typically the first measurement, at rest)."""
        self.z1 = self._p1 = y
        self.z2 = self._p2 = ydot
        self.z3 = self._p3 = f
        self._initialised = True

    def correct(self, y: float) -> tuple[float, float, float]:
        """Fold in the measurement of this sample; return the corrected (z1, z2, z3)."""
        if not self._initialised:
            self.reset(y)
        e = y - self._p1
        if self.angular:
            e = wrap_angle(e)
        self.z1 = self._p1 + self.l1 * e
        self.z2 = self._p2 + self.l2 * e
        self.z3 = self._p3 + self.l3 * e
        return self.z1, self.z2, self.z3

    def predict(self, u: float) -> None:
        """Propagate to the next sample with the input u actually applied over this one."""
        h = self.h
        z2, z3 = self.z2, self.z3
        bu = self._b0 * u + z3
        self._p1 = self.z1 + h * z2 + 0.5 * h * h * bu
        self._p2 = z2 + h * bu
        self._p3 = z3
        self._u_last = u

    def error_matrix(self) -> np.ndarray:
        """The estimation-error transition matrix; its eigenvalues are the observer poles."""
        h = self.h
        Ad = np.array([[1.0, h, h * h / 2.0], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
        L = np.array([[self.l1], [self.l2], [self.l3]])
        C = np.array([[1.0, 0.0, 0.0]])
        return (np.eye(3) - L @ C) @ Ad


def _check_positive(name: str, value: float) -> None:
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0.0:
        raise ObserverConfigError(f"{name} must be a positive finite number, got {value!r}")
