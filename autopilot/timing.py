"""Control-loop timing: period, lateness and compute time percentiles, overruns.

Judged by p99 and overrun counts, not by the maximum: a shared VM stalls 7-40 ms now and
then. Each quantity goes into a histogram of 10 us bins up to 100 ms, so the
percentiles cover the whole run (a 5-minute real-time test, not its last seconds) at the cost
of one increment per tick.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BIN = 10e-6
BINS = 10_000


@dataclass(frozen=True)
class TimingStats:
    """Milliseconds over the whole run; overruns are ticks started more than a period late."""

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


class _Histogram:
    def __init__(self) -> None:
        self.counts = np.zeros(BINS + 1, dtype=np.int64)

    def add(self, seconds: float) -> None:
        i = int(seconds / BIN) if seconds > 0.0 else 0
        self.counts[i if i < BINS else BINS] += 1

    def percentile_ms(self, q: float) -> float:
        total = int(self.counts.sum())
        if total == 0:
            return 0.0
        i = int(np.searchsorted(np.cumsum(self.counts), q / 100.0 * total))
        return (i + 0.5) * BIN * 1e3


class LoopTimer:
    """Record each tick's start (actual vs. scheduled) and its compute time."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._period = _Histogram()
        self._late = _Histogram()
        self._compute = _Histogram()
        self._last_start: float | None = None
        self.ticks = 0
        self.overruns = 0

    def record(self, scheduled: float, started: float, finished: float) -> None:
        if self._last_start is not None:
            self._period.add(started - self._last_start)
        self._last_start = started
        late = started - scheduled
        self._late.add(late)
        self._compute.add(finished - started)
        if late > self.period:
            self.overruns += 1
        self.ticks += 1

    def stats(self) -> TimingStats:
        return TimingStats(
            self._period.percentile_ms(50),
            self._period.percentile_ms(99),
            self._late.percentile_ms(99),
            self._compute.percentile_ms(50),
            self._compute.percentile_ms(99),
            self.overruns,
            self.ticks,
        )
