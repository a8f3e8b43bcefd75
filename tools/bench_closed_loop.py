"""Benchmark: the in-process closed loop on the paper's spiral (100 Hz control), with the ideal
pose and with the navigation sensors and the estimator in the loop.

Prints the speed-up over real time in wall-clock and in CPU time (the CPU figure is the one to
trust on a shared machine), with the physics rate it ran at. With ``--nav both`` (the default)
the two navigations run alternately, ``--repeat`` times each, so a machine whose speed drifts
slows both alike, and the ratio of their median CPU times is printed: the cost of the
estimator in the loop. Targets: at least 300x real time; sensors at most 1.30 x ideal
(issue 20). The spiral's seafloor is put below its end (``--seafloor``), so the DVL has its
bottom in the last 50 m only, as a real dive to that depth.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.vehicle import VehicleParams, load_vehicle
from sitl.closed_loop import NavMode, run_closed_loop
from sitl.dynamics import VehicleState

TARGET_SPEEDUP = 300.0
TARGET_RATIO = 1.30


def with_seafloor(vehicle: VehicleParams, depth: float) -> VehicleParams:
    """The vehicle with the DVL's seafloor at ``depth`` m."""
    return dataclasses.replace(
        vehicle, sensors=dataclasses.replace(vehicle.sensors, seafloor_depth=depth)
    )


def time_run(
    vehicle: VehicleParams, kind: str, duration: float, nav: NavMode
) -> tuple[float, float]:
    """(wall s, CPU s) of one run of the spiral."""
    spiral = PaperSpiral()
    p0 = spiral.sample(0.0).pos
    start = VehicleState(0.0, p0[0], p0[1], p0[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    controller = make_controller(vehicle, kind, 100.0)
    w0, c0 = time.perf_counter(), time.process_time()
    run_closed_loop(vehicle, controller, spiral, duration, start, nav=nav)
    return time.perf_counter() - w0, time.process_time() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nav", choices=("ideal", "sensors", "both"), default="both")
    ap.add_argument("--seafloor", type=float, default=None, help="m (default: duration + 30)")
    args = ap.parse_args()
    if args.repeat < 1 or args.duration <= 0:
        ap.error("--repeat must be at least 1 and --duration positive")
    seafloor = args.seafloor if args.seafloor is not None else args.duration + 30.0
    vehicle = with_seafloor(load_vehicle("auv"), seafloor)
    navs: tuple[NavMode, ...] = ("ideal", "sensors") if args.nav == "both" else (args.nav,)
    wall: dict[str, list[float]] = {nav: [] for nav in navs}
    cpu: dict[str, list[float]] = {nav: [] for nav in navs}
    for _ in range(args.repeat):
        for nav in navs:
            w, c = time_run(vehicle, args.controller, args.duration, nav)
            wall[nav].append(w)
            cpu[nav].append(c)
    print(
        f"closed loop: {args.duration:g} s spiral, {args.controller}, control 100 Hz, "
        f"physics {vehicle.physics_rate:g} Hz ({vehicle.physics_rate / 100:g} steps per tick), "
        f"{args.repeat} runs each, medians"
    )
    for nav in navs:
        w, c = statistics.median(wall[nav]), statistics.median(cpu[nav])
        print(f"  {nav:7s} wall {w:.2f} s -> {args.duration / w:.0f}x real time")
        print(
            f"  {nav:7s} cpu  {c:.2f} s -> {args.duration / c:.0f}x real time "
            f"(target {TARGET_SPEEDUP:.0f}x), {c / args.duration * 1e4:.1f} us a tick"
        )
    if len(navs) == 2:
        ratios = [s / i for s, i in zip(cpu["sensors"], cpu["ideal"], strict=True)]
        ratio = statistics.median(cpu["sensors"]) / statistics.median(cpu["ideal"])
        print(
            f"  sensors / ideal, cpu: {ratio:.2f} of medians; pairs "
            f"{min(ratios):.2f}-{max(ratios):.2f} (target at most {TARGET_RATIO:.2f})"
        )


if __name__ == "__main__":
    main()
