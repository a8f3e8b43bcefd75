"""Benchmark: the navigation estimator's cost per predict step and per update of each kind.

A 100 Hz loop runs the estimator on a vehicle moving at 1 m/s in a straight line with every
sensor at its rate (compass 10 Hz, depth 5 Hz, DVL 6 Hz, GPS 5 Hz, USBL 1 Hz delivered 1 s
late), and times each call on its own. Each tick also times, the same way, one control step of
today's autopilot (``MotionController.update`` of the bundled vehicle on the paper's spiral) and one
LADRC axis step (``LadrcAxis.compute`` then ``applied``), so load that comes and goes on a
shared machine weighs on all three alike. It prints the median of each kind (us, the timer's
own cost taken off) and its ratios to those two: the ratios carry over between machines, the
microseconds do not. Before the loop it measures today's whole in-process closed loop (physics,
sensor, control; CPU time per tick): the budget is 30 % of that per tick. After it, the
estimator as the autopilot runs it (``NavSource``: raw IMU frames calibrated, the compass at
50 Hz, depth 20 Hz, DVL 5 Hz, USBL 1 Hz delivered 1 s late, a verdict record per reading):
CPU time per tick over the whole run, the updates and the USBL replays included.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from autopilot.core.controller import make_controller
from autopilot.core.ladrc import AxisGains, LadrcAxis
from autopilot.core.navigation import Navigator
from autopilot.core.navigation.calibration import GRAVITY
from autopilot.core.navigation.source import NavSource
from autopilot.core.trajectory import PaperSpiral
from auvlink import nav_readings as sensors
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState

H = 0.01
RATES_HZ = {"compass": 10, "depth": 5, "dvl": 6, "gps": 5, "usbl": 1}
"""The sensors' rates in the loop, and in the per-tick figure."""
FIELD_GAUSS = 0.25
"""Horizontal magnetic field of the NavSource run."""


def _timer_cost_ns() -> float:
    clock = time.perf_counter_ns
    samples = []
    for _ in range(10000):
        start = clock()
        samples.append(clock() - start)
    return statistics.median(samples)


def _run_us(seconds: float, overhead: float) -> tuple[dict[str, float], Navigator]:
    axis = LadrcAxis(AxisGains(1.0, 10.0, 1 / 215), H)
    controller = make_controller(load_vehicle("auv"), "ladrc", 1.0 / H)
    spiral = PaperSpiral()
    p0 = spiral.sample(0.0).pos
    controller.reset(NavFix(0.0, p0[0], p0[1], p0[2], 0.0))
    nav = Navigator(0.0, 0.0, 0.0, 30.0, 0.3)
    nav.horizontal.vn, nav.horizontal.ve = math.cos(0.3), math.sin(0.3)
    kinds = ("control step", "ladrc axis step", "predict", *RATES_HZ, "estimate")
    times: dict[str, list[float]] = {k: [] for k in kinds}
    clock = time.perf_counter_ns
    pending: list[sensors.UsblFix] = []
    for k in range(1, round(seconds / H) + 1):
        t = k * H
        ref = spiral.sample(t)
        fix = NavFix(t, ref.pos[0], ref.pos[1], ref.pos[2], ref.pos[3])
        y = math.sin(k * 1e-3)
        u, psi = 1.0, 0.3
        x, y = t * math.cos(psi), t * math.sin(psi)
        imu = sensors.ImuSample(t, 0.0, 0.0, 0.0, 0.0)
        calls = [
            ("control step", lambda fix=fix, ref=ref: controller.update(fix, ref)),
            ("ladrc axis step", lambda y=y: axis.applied(axis.compute(y, 0.0, 0.0, 0.0))),
            ("predict", lambda imu=imu: nav.predict(imu)),
        ]
        if k % 10 == 0:
            calls.append(
                ("compass", lambda t=t, psi=psi: nav.fuse_compass(sensors.HeadingReading(t, psi)))
            )
        if k % 20 == 5:
            calls.append(("depth", lambda t=t: nav.fuse_depth(sensors.DepthReading(t, 30.0))))
        if k % 16 == 3:
            calls.append(("dvl", lambda t=t, u=u: nav.fuse_dvl(sensors.DvlReading(t, u, 0.0, 0.0))))
        if k % 20 == 7:
            calls.append(("gps", lambda t=t, x=x, y=y: nav.fuse_gps(sensors.GpsFix(t, x, y))))
        if k % 100 == 0:
            pending.append(sensors.UsblFix(t, x, y, 30.0, 300.0))
        if pending and pending[0].t <= t - 1.0:
            acoustic = pending.pop(0)
            calls.append(("usbl", lambda acoustic=acoustic: nav.fuse_usbl(acoustic)))
        calls.append(("estimate", nav.estimate))
        for kind, call in calls:
            start = clock()
            call()
            times[kind].append(clock() - start - overhead)
    return {k: statistics.median(v) / 1000.0 for k, v in times.items() if v}, nav


def _closed_loop_tick_us(seconds: float) -> float:
    """CPU time per control tick of today's in-process closed loop (physics, sensor, control)."""
    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    p0 = spiral.sample(0.0).pos
    start = VehicleState(0.0, p0[0], p0[1], p0[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    controller = make_controller(vehicle, "ladrc", 1.0 / H)
    cpu = time.process_time()
    run_closed_loop(vehicle, controller, spiral, seconds, start)
    return (time.process_time() - cpu) / (seconds / H) * 1e6


def _source_tick_us(seconds: float) -> tuple[float, NavSource]:
    """CPU time per sample of ``NavSource`` at 30 m, 1 m/s north-east: take, sample, clear."""
    source = NavSource()
    psi = 0.3
    c, s = math.cos(psi), math.sin(psi)
    mag = (FIELD_GAUSS * c, -FIELD_GAUSS * s, 0.4)
    still = ((0.0, 0.0, -GRAVITY), (0.0, 0.0, 0.0))
    pending: list[sensors.UsblFix] = []
    ticks = round(seconds / H)
    frames = [
        sensors.ImuFrame(k * H, *still, mag if k % 2 == 0 else None) for k in range(1, ticks + 1)
    ]
    cpu = time.process_time()
    for frame in frames:
        k = round(frame.t / H)
        t = frame.t
        x, y = t * c, t * s
        if k % 5 == 0:
            source.take(sensors.DepthReading(t, 30.0))
        if k % 20 == 3:
            source.take(sensors.DvlReading(t, 1.0, 0.0, 0.0))
        if k % 100 == 0:
            pending.append(sensors.UsblFix(t, x, y, 30.0, 300.0))
        if k == 1 or (pending and pending[0].t <= t - 1.0):
            source.take(pending.pop(0) if pending else sensors.UsblFix(t, x, y, 30.0, 300.0))
        source.sample(frame)
        source.verdicts.clear()
    return (time.process_time() - cpu) / ticks * 1e6, source


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=600.0, help="simulated seconds of the loop")
    args = ap.parse_args()
    loop = _closed_loop_tick_us(min(args.seconds, 200.0))
    costs, nav = _run_us(args.seconds, _timer_cost_ns())
    control, ladrc = costs.pop("control step"), costs.pop("ladrc axis step")
    print(f"in-process closed loop (spiral, CPU time): {loop:.2f} us per control tick")
    print(f"{'call (median)':30s} {'us':>7s} {'x ladrc':>8s} {'/ control':>9s} {'/ loop':>7s}")

    def row(name: str, us: float) -> None:
        print(f"{name:30s} {us:7.2f} {us / ladrc:8.2f} {us / control:9.2f} {us / loop:7.2f}")

    row("control step (4 axes + rest)", control)
    row("ladrc axis step", ladrc)
    for kind, us in costs.items():
        row(kind, us)
    tick = costs["predict"] + sum(costs[k] * hz * H for k, hz in RATES_HZ.items())
    row("per tick: predict + updates", tick)
    row("  + estimate() every tick", tick + costs["estimate"])
    counts = {k: (s.fused, s.gated, s.refused) for k, s in nav.stats.items()}
    print(f"fused, gated, refused: {counts}")
    source_us, source = _source_tick_us(min(args.seconds, 200.0))
    print(
        f"NavSource per sample (CPU time, all included): {source_us:.2f} us, "
        f"{source_us / loop:.2f} of a closed-loop tick; {source.counts_line()}"
    )


if __name__ == "__main__":
    main()
