"""Control-loop timing: period, lateness and compute time percentiles, overruns.

Judged by p99 and overrun counts, not by the maximum: the VM stalls 7-40 ms now and then
(REFERENCES.md). Samples go into fixed-size rings so the statistics cost nothing to keep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RING = 4096


@dataclass(frozen=True)
class TimingStats:
    """Milliseconds, over the last RING ticks; overruns and ticks over the whole run."""

    period_p50: float
    period_p99: float
    lateness_p99: float
    compute_p50: float
    compute_p99: float
    overruns: int
    ticks: int

    def line(self) -> str:
        return (
            f"period p50 {self.period_p50:.3f} ms p99 {self.period_p99:.3f} ms, lateness p99 "
            f"{self.lateness_p99:.3f} ms, compute p50 {self.compute_p50:.3f} ms p99 "
            f"{self.compute_p99:.3f} ms, overruns {self.overruns}/{self.ticks}"
        )


class LoopTimer:
    """Record each tick's start (actual vs. scheduled) and its compute time."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._period = np.zeros(RING)
        self._late = np.zeros(RING)
        self._compute = np.zeros(RING)
        self._last_start: float | None = None
        self.ticks = 0
        self.overruns = 0

    def record(self, scheduled: float, started: float, finished: float) -> None:
        i = self.ticks % RING
        if self._last_start is not None:
            self._period[i] = started - self._last_start
        else:
            self._period[i] = self.period
        self._last_start = started
        self._late[i] = max(0.0, started - scheduled)
        self._compute[i] = finished - started
        if started - scheduled > self.period:
            self.overruns += 1
        self.ticks += 1

    def stats(self) -> TimingStats:
        n = min(self.ticks, RING)
        if n == 0:
            return TimingStats(0, 0, 0, 0, 0, 0, 0)
        ms = 1e3
        p, late, c = self._period[:n], self._late[:n], self._compute[:n]
        return TimingStats(
            float(np.percentile(p, 50) * ms),
            float(np.percentile(p, 99) * ms),
            float(np.percentile(late, 99) * ms),
            float(np.percentile(c, 50) * ms),
            float(np.percentile(c, 99) * ms),
            self.overruns,
            self.ticks,
        )
