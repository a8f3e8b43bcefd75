"""Reproduce the paper's cases in one process, LADRC against PID, and print the results table.

Cases: the spiral of eq. (36) from rest at its start point; the same with the initial offset of
Fig. 11 (x0 = y0 = -1 m from the path); the spiral with the +20 % parameter errors of eqs.
37-38 alone; the spiral under the whole robustness set (Table 3 with eqs. 37-38). Each runs
with the paper's idealised thrusters (no limits, no lag) and with the bundled vehicle's real
ones. Per axis: time to enter and stay within 5 cm (0.01 rad for yaw), RMS and
max error after that, IAE over the run, peak force; for the robustness case the recovery time
after the 15 m heave displacement and the RMS error during the noise segment.
"""

from __future__ import annotations

from kernels import chosen  # first: it picks the compiled or the pure core before its import

# isort: split
import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from autopilot.core.controller import make_controller
from autopilot.core.trajectory import PaperSpiral
from auvlink.metrics import SETTLING_BAND, error_stats, settling_time
from auvlink.vehicle import load_vehicle
from sitl.closed_loop import RunLog, run_closed_loop
from sitl.dynamics import VehicleState
from sitl.events import paper_robustness

AXES = ("x", "y", "z", "psi")
TOL = SETTLING_BAND
STEP_TIME, NOISE_TIME = 300.0, 500.0


@dataclass(frozen=True)
class Case:
    name: str
    offset: tuple[float, float]
    robustness: bool = False
    parameter_errors_only: bool = False


CASES = (
    Case("spiral", (0.0, 0.0)),
    Case("offset", (-1.0, -1.0)),
    Case("params", (0.0, 0.0), parameter_errors_only=True),
    Case("robust", (0.0, 0.0), robustness=True),
)


def run_case(case: Case, kind: str, limited: bool, duration: float) -> RunLog:
    vehicle = load_vehicle("auv")
    plant = vehicle if limited else vehicle.unlimited()
    spiral = PaperSpiral()
    p = spiral.sample(0.0).pos
    start = VehicleState(0.0, p[0] + case.offset[0], p[1] + case.offset[1], p[2], 0.0, 0, 0, 0, 0)
    events = paper_robustness(STEP_TIME, NOISE_TIME) if case.robustness else ()
    if case.parameter_errors_only:
        events = paper_robustness(STEP_TIME, NOISE_TIME)[:1]
    controller = make_controller(plant, kind)
    return run_closed_loop(plant, controller, spiral, duration, start, events, seed=1)


def case_rows(case: Case, kind: str, limited: bool, log: RunLog) -> list[list[str]]:
    e = log.tracking_error()
    rows = []
    window = log.t < (STEP_TIME - 1e-6 if case.robustness else np.inf)
    for i, axis in enumerate(AXES):
        stats = error_stats(log.t[window], e[window, i], TOL[i])
        unit = 1e3 if i < 3 else math.degrees(1.0)
        row = [
            case.name,
            kind,
            "yes" if limited else "no",
            axis,
            _fmt(stats.settling, 2),
            _fmt(stats.rms * unit, 3),
            _fmt(stats.max * unit, 3),
            _fmt(float(np.trapezoid(np.abs(e[:, i]), log.t)), 2),
            _fmt(float(np.max(np.abs(log.force[:, i]))), 0),
        ]
        if case.robustness:
            rec = settling_time(log.t, e[:, i], TOL[i], t0=STEP_TIME)
            noisy = log.t >= NOISE_TIME + 5.0
            row += [_fmt(rec, 2), _fmt(float(np.sqrt(np.mean(e[noisy, i] ** 2))) * unit, 3)]
        else:
            row += ["", ""]
        rows.append(row)
    return rows


def _fmt(v: float, digits: int) -> str:
    return "never" if not np.isfinite(v) else f"{v:.{digits}f}"


HEADER = [
    "case",
    "ctrl",
    "limits",
    "axis",
    "settle s",
    "RMS mm|mdeg",
    "max mm|mdeg",
    "IAE",
    "peak F N|Nm",
    "recover s",
    "noise RMS",
]


def markdown(rows: list[list[str]], header: list[str] = HEADER) -> str:
    """A markdown table of ``rows`` under ``header``."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=700.0, help="seconds per run (>= 600)")
    ap.add_argument("--markdown", type=Path, help="also write the table to this file")
    args = ap.parse_args()
    print(f"paper_results: core {chosen.RUNS}", file=sys.stderr)
    runs = [(c, k, lim) for c in CASES for lim in (False, True) for k in ("ladrc", "pid")]
    rows: list[list[str]] = []
    iae: dict[tuple, float] = {}
    for case, kind, limited in tqdm(runs, desc="paper cases", unit="run"):
        log = run_case(case, kind, limited, args.duration)
        rows += case_rows(case, kind, limited, log)
        e = np.abs(log.tracking_error())
        iae[case.name, kind, limited] = float(sum(np.trapezoid(e[:, i], log.t) for i in range(3)))
    table = markdown(rows)
    print(table)
    print()
    for case in CASES:
        for limited in (False, True):
            ratio = iae[case.name, "ladrc", limited] / iae[case.name, "pid", limited]
            print(
                f"{case.name:7s} limits={'yes' if limited else 'no '}: "
                f"LADRC/PID IAE (x+y+z) = {ratio:.3f}"
            )
    if args.markdown:
        args.markdown.write_text(table + "\n")


if __name__ == "__main__":
    main()
