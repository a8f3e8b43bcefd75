"""Benchmark: the two designs of issue 21 against the scalar loop, in one run.

Each round flies, in a fresh process each and in turn: the scalar in-process loop
(``run_closed_loop`` with the LADRC controller, interpreted), the same loop with the modules
mypyc compiled (``kernels.compiled``; built first if missing), and the ensemble kernel
(``kernels.ensemble``) at each ``--lanes`` size. Every flight is the paper's robustness case
(eq. 36 spiral, the parameter scale, a current, the heave displacement, the position noise)
with magnitudes drawn per draw as the bundled campaign draws them; ``--duration`` shortens it,
the displacement at half the run and the noise from 5/6 of it.

Prints CPU seconds per draw and per 1000 s flown, and each variant's ratio to the scalar loop
of the same round: medians and ranges over the rounds. The scalar and compiled flights print
their run digests, which must be equal.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import time

from kernels import compiled


def draw_events(index: int, duration: float) -> tuple:
    """Draw ``index`` of the robustness case, magnitudes as paper-robustness-mc draws them."""
    from sitl.events import Displacement, OceanCurrent, ParameterScale, PositionNoise

    rng = random.Random(index)
    scale = tuple((k, rng.uniform(0.8, 1.2)) for k in ("m11", "m33", "d11", "d33"))
    speed, towards = rng.uniform(0.0, 0.3), math.radians(rng.uniform(0.0, 360.0))
    return (
        ParameterScale(0.0, scale),
        OceanCurrent(0.0, speed * math.cos(towards), speed * math.sin(towards), 0.0),
        Displacement(duration / 2.0, dz=rng.uniform(10.0, 20.0)),
        PositionNoise(duration * 5.0 / 6.0, x=rng.uniform(0.01, 0.03)),
    )


def worker(variant: str, lanes: int, duration: float, draws: int) -> dict:
    """Fly in this process; CPU seconds per draw (and digests of the scalar flights)."""
    if variant == "compiled":
        compiled.activate(compiled.DEFAULT_DIR)
    from autopilot.core.controller import make_controller
    from autopilot.core.trajectory import PaperSpiral
    from auvlink.vehicle import load_vehicle
    from campaign.metrics import run_digest
    from sitl.closed_loop import run_closed_loop
    from sitl.dynamics import VehicleState

    vehicle = load_vehicle("auv")
    spiral = PaperSpiral()
    p = spiral.sample(0.0).pos
    start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
    out: dict = {"modules": sorted(set(compiled.loaded().values()))}
    if variant == "ensemble":
        from kernels.ensemble import Lane, fly_ensemble

        batch = [Lane(draw_events(i, duration), i) for i in range(lanes)]
        c0 = time.process_time()
        fly_ensemble(vehicle, spiral, duration, start, batch, record=False)
        out["cpu_per_draw"] = (time.process_time() - c0) / lanes
        return out
    cpu, digests = [], []
    for i in range(draws):
        controller = make_controller(vehicle, "ladrc")
        c0 = time.process_time()
        log = run_closed_loop(
            vehicle, controller, spiral, duration, start, draw_events(i, duration), seed=i
        )
        cpu.append(time.process_time() - c0)
        digests.append(run_digest(log))
    out["cpu_per_draw"] = statistics.median(cpu)
    out["digests"] = digests
    return out


def spawn(variant: str, lanes: int, duration: float, draws: int) -> dict:
    cmd = [sys.executable, "-m", "tools.bench_speed_designs", "--worker", variant]
    cmd += ["--lanes", str(lanes), "--duration", str(duration), "--draws", str(draws)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, env=dict(os.environ))
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="seconds flown per draw")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--draws", type=int, default=3, help="scalar draws per round (median)")
    ap.add_argument("--lanes", type=int, action="append", help="ensemble sizes (1 10 100 1000)")
    ap.add_argument("--worker", choices=("scalar", "compiled", "ensemble"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        lanes = args.lanes[0] if args.lanes else 1
        print(json.dumps(worker(args.worker, lanes, args.duration, args.draws)))
        return
    sizes = args.lanes or [1, 10, 100, 1000]
    if not compiled.loadable(compiled.DEFAULT_DIR):
        print(f"building the compiled modules into {compiled.DEFAULT_DIR} ...", flush=True)
        compiled.build(compiled.DEFAULT_DIR)
    variants = [("scalar", 1), ("compiled", 1)] + [("ensemble", n) for n in sizes]
    cpu: dict[tuple, list[float]] = {v: [] for v in variants}
    ratio: dict[tuple, list[float]] = {v: [] for v in variants}
    for r in range(args.rounds):
        results = {}
        for variant, n in variants:
            results[variant, n] = spawn(variant, n, args.duration, args.draws)
        base = results["scalar", 1]["cpu_per_draw"]
        same = results["scalar", 1]["digests"] == results["compiled", 1]["digests"]
        print(
            f"round {r + 1}: scalar {base:.3f} s a draw; compiled modules "
            f"{results['compiled', 1]['modules']}; digests "
            f"{'equal' if same else 'DIFFER'}",
            flush=True,
        )
        for v in variants:
            cpu[v].append(results[v]["cpu_per_draw"])
            ratio[v].append(base / results[v]["cpu_per_draw"])
    print(
        f"\nthe robustness case, {args.duration:g} s a draw; {args.rounds} rounds, "
        "medians (ranges); CPU time"
    )
    print(f"{'variant':16s} {'s / draw':>10s} {'x real time':>12s} {'vs scalar':>22s}")
    for (variant, n), values in cpu.items():
        name = variant if variant != "ensemble" else f"ensemble N={n}"
        med = statistics.median(values)
        rs = ratio[variant, n]
        print(
            f"{name:16s} {med:10.4f} {args.duration / med:12.0f} "
            f"{statistics.median(rs):8.2f} ({min(rs):.2f}-{max(rs):.2f})"
        )


if __name__ == "__main__":
    main()
