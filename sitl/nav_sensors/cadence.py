"""When a sensor measures: at the instants k / rate of simulation time."""

from __future__ import annotations

import math

TIME_TOLERANCE = 1e-9
"""An instant at t is reached by a sample at t - TIME_TOLERANCE (sample times are float sums)."""


class Cadence:
    """The instants k / rate, k = 0, 1, 2, ...; ``due(t)`` is True once at the first sample at or
    after each (a sample that skips instants catches up: one reading, the next instant after it)."""

    __slots__ = ("period", "next", "_k")

    def __init__(self, rate: float) -> None:
        self.period = 1.0 / rate
        self.next = 0.0
        self._k = 0

    def due(self, t: float) -> bool:
        if t + TIME_TOLERANCE < self.next:
            return False
        self._k = max(self._k + 1, math.floor((t + TIME_TOLERANCE) / self.period) + 1)
        self.next = self._k * self.period
        return True
