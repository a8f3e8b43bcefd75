"""Innovation gates and per-sensor counters.

A measurement is fused only if its normalised innovation squared, NIS = nu' S^-1 nu, is
within a chi-square gate. The gate is given as ArduPilot's EK3_*_I_GATE are, in standard
deviations g of a one-dimensional innovation; for k dimensions the threshold is the
chi-square quantile of the same tail probability, 2 (1 - Phi(g)): g^2 for k = 1, and for the
2 and 3 dimensions of the position and velocity fixes the root of the closed-form tail.
The test ratio reported, sqrt(NIS / threshold), is ArduPilot's innovation / gate: above 1 the
measurement was gated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

FUSED, GATED = "fused", "gated"
REASONS = ("nonfinite", "backwards", "future", "jump", "invalid", "too_old")
"""Why a reading is refused before its innovation is looked at: a NaN or infinite field, a
stamp not after the last fused one of its sensor, a stamp after now, a value beyond a physical
bound, a DVL without bottom lock, a delayed fix older than the history kept."""


def chi2_survival(x: float, dof: int) -> float:
    """P(chi-square of ``dof`` degrees > x), in closed form for the 1, 2 and 3 dimensions here."""
    if dof == 1:
        return math.erfc(math.sqrt(x / 2.0))
    if dof == 2:
        return math.exp(-x / 2.0)
    if dof == 3:
        return math.erfc(math.sqrt(x / 2.0)) + math.sqrt(2.0 * x / math.pi) * math.exp(-x / 2.0)
    raise ValueError(f"no measurement here has {dof} dimensions")


def chi2_gate(sigmas: float, dof: int) -> float:
    """The NIS threshold of a k-dimensional innovation for a gate of ``sigmas`` in 1-D terms:
    the x whose tail equals a two-sided g-sigma tail, by bisection (when a gate is set, not per
    step)."""
    if dof == 1:
        return sigmas * sigmas
    tail = math.erfc(sigmas / math.sqrt(2.0))
    lo, hi = 0.0, sigmas * sigmas + 20.0 * dof
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_survival(mid, dof) > tail:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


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
    verdict: str = ""
    """What became of the last reading: fused, gated or the reason it was refused."""

    def refuse(self, reason: str) -> bool:
        self.rejected[reason] += 1
        self.verdict = reason
        return False

    def judge(self, innovation: tuple[float, ...], nis: float, threshold: float) -> bool:
        """Record the innovation; True if it passes the gate (counted as fused), else gated."""
        self.innovation = innovation
        self.nis = nis
        self.test_ratio = math.sqrt(nis / threshold)
        if nis > threshold:
            self.gated += 1
            self.verdict = GATED
            return False
        self.fused += 1
        self.verdict = FUSED
        return True

    @property
    def refused(self) -> int:
        return sum(self.rejected.values())
