"""Benchmark: the in-process closed loop on the paper's spiral (100 Hz control), with the ideal
pose and with the navigation sensors and the estimator in the loop.

Prints the speed-up over real time in wall-clock and in CPU time (the CPU figure is the one to
trust on a shared machine), with the physics rate it ran at. With ``--nav both`` (the default)
the two navigations run alternately, ``--repeat`` times each, so a machine whose speed drifts
slows both alike, and the ratio of their median CPU times is printed: the cost of the
estimator in the loop. Targets: at least 300x real time; sensors at most 1.30 x ideal
(issue 20). The spiral's seafloor is put below its end (``--seafloor``), so the DVL has its
bottom in the last 50 m only, as a real dive to that depth.

``--build pure|compiled|both`` flies each run in a fresh process with that form of the core
(kernels/compiled.py), the forms alternated, and with both prints the ratio of their median
CPU times (target: compiled at least 3.2 x pure, 1000x real time where pure is 320x); with
``--nav both`` too, each form's sensors / ideal ratio, from the same alternated runs. Without
it the runs fly in this process, with the core ``kernels.chosen`` took.
"""

from __future__ import annotations

from kernels import chosen  # first: it picks the compiled or the pure core before its import

# isort: split
import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.vehicle import VehicleParams, load_vehicle
from sitl.closed_loop import NavMode, run_closed_loop
from sitl.dynamics import VehicleState

TARGET_SPEEDUP = 300.0
TARGET_RATIO = 1.30
TARGET_COMPILED = 3.2
"""Compiled over pure CPU time: 1000x real time where the pure loop is 320x (issue 21)."""
BUILDS = {"pure": "0", "compiled": "1"}
"""Each form of the core and the AUV_COMPILED its process gets."""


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


def time_in_process(
    build: str, kind: str, duration: float, nav: NavMode, seafloor: float
) -> tuple[float, float]:
    """(wall s, CPU s) of one run in a fresh process with the ``build`` form of the core."""
    args = [sys.executable, "-m", "tools.bench_closed_loop", "--one", "--nav", nav]
    args += ["--controller", kind, "--duration", str(duration), "--seafloor", str(seafloor)]
    env = {**os.environ, "AUV_COMPILED": BUILDS[build]}
    done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
    got = json.loads(done.stdout)
    if not got["runs"].startswith(build):
        raise SystemExit(f"bench_closed_loop: asked for the {build} core, got {got['runs']}")
    return got["wall"], got["cpu"]


def compare_builds(args: argparse.Namespace, navs: tuple[NavMode, ...], seafloor: float) -> None:
    """Each nav with each form, alternated, fresh process each; medians and their ratio."""
    builds = ("pure", "compiled") if args.build == "both" else (args.build,)
    cpu: dict[tuple[str, str], list[float]] = {(b, n): [] for b in builds for n in navs}
    for _ in range(args.repeat):
        for nav in navs:
            for build in builds:
                cpu[build, nav].append(
                    time_in_process(build, args.controller, args.duration, nav, seafloor)[1]
                )
    print(
        f"closed loop: {args.duration:g} s spiral, {args.controller}, control 100 Hz, "
        f"{args.repeat} runs each form, fresh process each, alternated, CPU medians"
    )
    for nav in navs:
        for build in builds:
            c = statistics.median(cpu[build, nav])
            print(
                f"  {nav:7s} {build:8s} cpu {c:.2f} s -> {args.duration / c:.0f}x real time, "
                f"{c / args.duration * 1e4:.1f} us a tick"
            )
        if len(builds) == 2:
            pairs = [p / c for p, c in zip(cpu["pure", nav], cpu["compiled", nav], strict=True)]
            ratio = statistics.median(cpu["pure", nav]) / statistics.median(cpu["compiled", nav])
            print(
                f"  {nav:7s} compiled / pure speed: {ratio:.2f} of medians; pairs "
                f"{min(pairs):.2f}-{max(pairs):.2f} (target at least {TARGET_COMPILED:.1f})"
            )
    if len(navs) == 2:
        for build in builds:
            print_nav_ratio(f"{build:8s} ", cpu[build, "sensors"], cpu[build, "ideal"])


def print_nav_ratio(label: str, sensors: list[float], ideal: list[float]) -> None:
    """The sensors run's CPU over the ideal one's: of the medians, and the alternated pairs'."""
    ratios = [s / i for s, i in zip(sensors, ideal, strict=True)]
    ratio = statistics.median(sensors) / statistics.median(ideal)
    print(
        f"  {label}sensors / ideal, cpu: {ratio:.2f} of medians; pairs "
        f"{min(ratios):.2f}-{max(ratios):.2f} (target at most {TARGET_RATIO:.2f})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=1000.0)
    ap.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nav", choices=("ideal", "sensors", "both"), default="both")
    ap.add_argument("--seafloor", type=float, default=None, help="m (default: duration + 30)")
    ap.add_argument(
        "--build",
        choices=("pure", "compiled", "both"),
        help="fly each run in a fresh process with this form of the core (both: alternated)",
    )
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.repeat < 1 or args.duration <= 0:
        ap.error("--repeat must be at least 1 and --duration positive")
    seafloor = args.seafloor if args.seafloor is not None else args.duration + 30.0
    if args.one:  # one run for compare_builds, in the process it started
        vehicle = with_seafloor(load_vehicle("auv"), seafloor)
        wall, cpu = time_run(vehicle, args.controller, args.duration, args.nav)
        print(json.dumps({"runs": chosen.RUNS, "wall": wall, "cpu": cpu}))
        return
    vehicle = with_seafloor(load_vehicle("auv"), seafloor)
    navs: tuple[NavMode, ...] = ("ideal", "sensors") if args.nav == "both" else (args.nav,)
    if args.build is not None:
        compare_builds(args, navs, seafloor)
        return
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
        f"{args.repeat} runs each, medians, core {chosen.RUNS}"
    )
    for nav in navs:
        w, c = statistics.median(wall[nav]), statistics.median(cpu[nav])
        print(f"  {nav:7s} wall {w:.2f} s -> {args.duration / w:.0f}x real time")
        print(
            f"  {nav:7s} cpu  {c:.2f} s -> {args.duration / c:.0f}x real time "
            f"(target {TARGET_SPEEDUP:.0f}x), {c / args.duration * 1e4:.1f} us a tick"
        )
    if len(navs) == 2:
        print_nav_ratio("", cpu["sensors"], cpu["ideal"])


if __name__ == "__main__":
    main()
