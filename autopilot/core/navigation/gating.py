"""Innovation gates and per-sensor counters.

A measurement is fused only if its normalised innovation squared, NIS = nu' S^-1 nu, is
within a chi-square gate. The gate is given as ArduPilot's EK3_*_I_GATE are, in standard
deviations g of a one-dimensional innovation; for k dimensions the threshold is the
chi-square quantile of the same tail probability, 2 (1 - Phi(g)): exactly g^2 for k = 1, and
the Wilson-Hilferty cube (Wilson and Hilferty 1931, accurate to about 1 % here) for k > 1.
The test ratio reported, sqrt(NIS / threshold), is ArduPilot's innovation / gate: above 1 the
measurement was gated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

REASONS = ("nonfinite", "backwards", "future", "jump", "invalid", "too_old")
"""Why a reading is refused before its innovation is looked at: a NaN or infinite field, a
stamp not after the last fused one of its sensor, a stamp after now, a value beyond a physical
bound, a DVL without bottom lock, a delayed fix older than the history kept."""


def _upper_normal_quantile(p: float) -> float:
    """z with 1 - Phi(z) = p, by bisection on erfc (called when a gate is set, not per step)."""
    lo, hi = -40.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if 0.5 * math.erfc(mid / math.sqrt(2.0)) > p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def chi2_gate(sigmas: float, dof: int) -> float:
    """The NIS threshold of a k-dimensional innovation for a gate of ``sigmas`` in 1-D terms."""
    if dof == 1:
        return sigmas * sigmas
    tail = math.erfc(sigmas / math.sqrt(2.0))
    z = _upper_normal_quantile(tail)
    a = 2.0 / (9.0 * dof)
    return dof * (1.0 - a + z * math.sqrt(a)) ** 3


@dataclass(slots=True)
class SensorStats:
    """One sensor's record: fused, gated by innovation, refused per reason, the last innovation
    (one entry per measured component) with its NIS and test ratio, and the last fused stamp."""

    fused: int = 0
    gated: int = 0
    rejected: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REASONS, 0))
    innovation: tuple[float, ...] = ()
    nis: float = math.nan
    test_ratio: float = 0.0
    last_t: float = -math.inf

    def refuse(self, reason: str) -> bool:
        self.rejected[reason] += 1
        return False

    def judge(self, innovation: tuple[float, ...], nis: float, threshold: float) -> bool:
        """Record the innovation; True if it passes the gate (counted as fused), else gated."""
        self.innovation = innovation
        self.nis = nis
        self.test_ratio = math.sqrt(nis / threshold)
        if nis > threshold:
            self.gated += 1
            return False
        self.fused += 1
        return True

    @property
    def refused(self) -> int:
        return sum(self.rejected.values())
