"""Benchmark: the in-process closed loop on the paper's 1000 s spiral (100 Hz control).

Prints the speed-up over real time in wall-clock and in CPU time (the CPU figure is the one to
trust on a shared machine), with the physics rate it ran at. Target: at least 300x.
"""

from __future__ import annotations

import argparse
import time

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    p0 = spiral.sample(0.0).pos
    start = VehicleState(0.0, p0[0], p0[1], p0[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    best_wall = best_cpu = float("inf")
    for _ in range(args.repeat):
        controller = make_controller(vehicle, args.controller, 100.0)
        w0, c0 = time.perf_counter(), time.process_time()
        run_closed_loop(vehicle, controller, spiral, args.duration, start)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    print(
        f"closed loop: {args.duration:g} s spiral, {args.controller}, control 100 Hz, "
        f"physics {vehicle.physics_rate:g} Hz ({vehicle.physics_rate / 100:g} steps per tick)"
    )
    print(f"  wall {best_wall:.2f} s -> {args.duration / best_wall:.0f}x real time")
    print(f"  cpu  {best_cpu:.2f} s -> {args.duration / best_cpu:.0f}x real time (target 300x)")


if __name__ == "__main__":
    main()
