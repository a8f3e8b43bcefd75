"""Benchmark: the navigation estimator's cost per predict step and per update of each kind.

Medians over many repetitions of one call (us), each against one call of the LADRC axis step
(``LadrcAxis.compute`` then ``applied``) measured in the same run: the ratio carries over
between machines, the microseconds do not. The control step this must fit beside costs about
30-40 us; the budget is 30 % of it.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable

from autopilot.core.ladrc import AxisGains, LadrcAxis
from autopilot.core.navigation import (
    DepthReading,
    DvlReading,
    GpsFix,
    HeadingReading,
    ImuSample,
    Navigator,
    UsblFix,
)  # fmt: skip

H = 0.01


def _median_us(call: Callable[[int], object], batches: int, per_batch: int) -> float:
    """Median over ``batches`` of the mean cost of ``per_batch`` calls of call(i), in us."""
    costs = []
    i = 0
    for _ in range(batches):
        start = time.perf_counter_ns()
        for _ in range(per_batch):
            call(i)
            i += 1
        costs.append((time.perf_counter_ns() - start) / per_batch / 1000.0)
    return statistics.median(costs)


class _Feed:
    """A navigator moving at 1 m/s, and readings consistent with it at any tick index i."""

    def __init__(self) -> None:
        self.nav = Navigator(0.0, 0.0, 0.0, 30.0, 0.0)
        self.k = 0

    def imu(self, _: int) -> None:
        self.k += 1
        self.nav.predict(ImuSample(self.k * H, 0.001, 0.01, 0.0, 0.0))

    def t(self) -> float:
        return self.nav.t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--batches", type=int, default=41)
    ap.add_argument("--per-batch", type=int, default=2000)
    args = ap.parse_args()
    b, n = args.batches, args.per_batch

    axis = LadrcAxis(AxisGains(1.0, 10.0, 1 / 215), H)

    def ladrc(i: int) -> None:
        axis.applied(axis.compute(math.sin(i * 1e-3), 0.0, 0.0, 0.0))

    feed = _Feed()
    nav = feed.nav

    def with_tick(fuse: Callable[[float], object]) -> Callable[[int], None]:
        def call(i: int) -> None:
            feed.imu(i)
            fuse(nav.t)

        return call

    def usbl(t: float) -> None:
        nav.fuse_usbl(UsblFix(t - 1.0, nav.horizontal.xn, nav.horizontal.xe, nav.vertical.z, 200.0))

    rows = [
        ("ladrc axis step (compute + applied)", _median_us(ladrc, b, n)),
        ("predict (IMU tick)", _median_us(feed.imu, b, n)),
    ]
    tick = rows[1][1]
    updates = [
        ("compass", lambda t: nav.fuse_compass(HeadingReading(t, nav.heading.psi))),
        ("depth", lambda t: nav.fuse_depth(DepthReading(t, nav.vertical.z))),
        ("dvl", lambda t: nav.fuse_dvl(DvlReading(t, 0.0, 0.0, 0.0))),
        ("gps", lambda t: nav.fuse_gps(GpsFix(t, nav.horizontal.xn, nav.horizontal.xe))),
        ("usbl, 1 s delayed", usbl),
    ]
    for name, fuse in updates:
        per_call = b if name.startswith("usbl") else n
        total = _median_us(with_tick(fuse), b, per_call // (100 if per_call == b else 1) or 1)
        rows.append((f"{name} update", total - tick))
    base = rows[0][1]
    print(f"{'call':40s} {'us':>8s} {'x ladrc':>8s}")
    for name, us in rows:
        print(f"{name:40s} {us:8.2f} {us / base:8.2f}")
    typical = tick + sum(
        us * rate / 100.0 for (name, us), rate in zip(rows[2:], (10, 5, 6, 0, 1), strict=True)
    )
    print(f"{'per 100 Hz tick, typical rates':40s} {typical:8.2f} {typical / base:8.2f}")
    print(
        "  (compass 10 Hz, depth 5 Hz, DVL 6 Hz, USBL 1 Hz, no GPS: predict + the updates' share)"
    )


if __name__ == "__main__":
    main()
