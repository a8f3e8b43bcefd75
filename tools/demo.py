"""The main job: the paper's spiral flown by the bundled AUV, with a summary of how it went.

Runs the in-process closed loop (plant, sensor, LADRC at 100 Hz) on eq. (36) for 1000 s, down
to 1000 m, with the bundled vehicle's real thrusters, and writes out/demo/summary.txt.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from tqdm import tqdm

from autopilot.controller import make_controller
from autopilot.trajectory import PaperSpiral
from auvlink.metrics import error_stats
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState

DURATION = 1000.0
OUT = Path("out/demo")


def main() -> None:
    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    p = spiral.sample(0.0).pos
    start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    bar = tqdm(total=DURATION, unit="sim s", desc="spiral")

    def progress(t: float) -> None:
        bar.update(t - bar.n)

    wall = time.perf_counter()
    log = run_closed_loop(
        vehicle, make_controller(vehicle), spiral, DURATION, start, progress=progress
    )
    wall = time.perf_counter() - wall
    bar.update(DURATION - bar.n)
    bar.close()
    e = log.tracking_error()
    lines = [
        f"paper spiral (eq. 36), vehicle '{vehicle.name}', LADRC at 100 Hz, "
        f"{DURATION:g} s simulated in {wall:.1f} s ({DURATION / wall:.0f}x real time)",
        f"final depth {log.truth[-1, 2]:.1f} m, time in thrust saturation "
        f"{100 * log.saturated.mean():.2f} %",
        "axis  settle(s)  RMS after   max after   IAE",
    ]
    for i, (axis, tol) in enumerate(
        zip(("x", "y", "z", "psi"), (0.05, 0.05, 0.05, 0.01), strict=True)
    ):
        s = error_stats(log.t, e[:, i], tol)
        scale, unit = (1e3, "mm") if i < 3 else (math.degrees(1.0) * 1e3, "mdeg")
        lines.append(
            f"{axis:4s}  {s.settling:8.2f}  {s.rms * scale:7.3f} {unit:4s} "
            f"{s.max * scale:7.3f} {unit:4s} {s.iae:.3f}"
        )
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "summary.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"summary written to {OUT / 'summary.txt'}")


if __name__ == "__main__":
    main()
