"""The paper's figures and results from MCAP logs of lockstep runs of the whole stack.

For each case (the spiral, and the spiral under the `paper-robustness` scenario) and each
controller (LADRC, PID), starts `sitl --lockstep` and `autopilot --controller X`, flies the
spiral with `groundstation spiral --run --record`, then reviews the logs with `groundstation
log summary`, `log plot` and `log compare`. Everything lands in out/paper/: one MCAP log, one
summary and one figure folder per run, and a comparison per case.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from auvlink.processes import fly_spiral, groundstation
from kernels import compiled

OUT = Path("out/paper")
CASES = {"spiral": (), "robust": ("--scenario", "paper-robustness")}


def fly(case: str, controller: str, depth: float) -> Path:
    folder = OUT / f"{case}-{controller}"
    flight = fly_spiral(folder, controller, depth, CASES[case])
    if not flight.completed:
        raise SystemExit(f"paper_logs: {case} with {controller}: {'; '.join(flight.problems)}")
    summary = groundstation("log", "summary", str(flight.log), capture_output=True)
    (folder / "summary.txt").write_text(summary.stdout)
    groundstation("log", "plot", str(flight.log), "-o", str(folder / "plots"), capture_output=True)
    return flight.log


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--depth",
        type=float,
        default=650.0,
        help="spiral depth, m (650 covers the 300 s step and the 500 s noise)",
    )
    args = ap.parse_args()
    print(f"paper_logs: sitl's core {compiled.choice()[1]}", file=sys.stderr)
    for case in CASES:
        logs = [fly(case, controller, args.depth) for controller in ("ladrc", "pid")]
        compared = groundstation(
            "log",
            "compare",
            *map(str, logs),
            "-o",
            str(OUT / f"{case}-compare"),
            capture_output=True,
        )
        (OUT / f"{case}-compare.txt").write_text(compared.stdout)
        print(f"== {case}: LADRC against PID ({OUT / f'{case}-compare.txt'})")
        print(compared.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
