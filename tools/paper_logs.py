"""The paper's figures and results from MCAP logs of lockstep runs of the whole stack.

For each case (the spiral, and the spiral under the `paper-robustness` scenario) and each
controller (LADRC, PID), starts `sitl --lockstep` and `autopilot --controller X`, flies the
spiral with `groundstation spiral --run --record`, then reviews the logs with `groundstation
log summary`, `log plot` and `log compare`. Everything lands in out/paper/: one MCAP log, one
summary and one figure folder per run, and a comparison per case.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from collections.abc import Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

from tools.stack import BIN, Stack, published_counts

OUT = Path("out/paper")
CASES = {"spiral": (), "robust": ("--scenario", "paper-robustness")}


def groundstation(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "groundstation"), *args], text=True, **kwargs)


@dataclass(frozen=True)
class Flight:
    """One lockstep spiral flown by the real processes, and what they said when they stopped."""

    log: Path
    problems: tuple[str, ...]
    """Why the flight did not complete (the mission or a process): empty if it did."""
    published: dict[str, int]
    """Messages per topic that sitl and autopilot say they published (their exit lines)."""
    wall_s: float

    @property
    def completed(self) -> bool:
        return not self.problems


def fly_spiral(
    folder: Path,
    controller: str,
    depth: float,
    sitl_args: Sequence[str] = (),
    *,
    whole_run: bool = False,
    output: Path | None = None,
    timeout: float | None = None,
) -> Flight:
    """Fly the spiral to ``depth`` in lockstep with ``autopilot --controller controller``;
    the log is ``folder/flight.mcap``.

    By default `groundstation spiral --run --record` records the flight. With ``whole_run``,
    `groundstation record` is started before the processes and stopped after them instead, so
    the log holds everything they published and can be checked against their exit lines.
    With ``output``, the ground station's progress goes to that file, not the terminal. A
    flight still going after ``timeout`` wall seconds is stopped and did not complete.
    """
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / "flight.mcap"
    stack = Stack(folder)
    recorder = stack.recorder(log, "--force") if whole_run else None
    record = () if whole_run else ("--record", str(log), "--force")
    wall = time.monotonic()
    sim = autopilot = None
    problems: list[str] = []
    said = ""
    try:
        if recorder is not None:
            stack.wait_bus()
            time.sleep(0.5)  # the recorder subscribes just after its session opens
        sim = stack.sitl("--lockstep", *sitl_args)
        autopilot = stack.autopilot("--controller", controller)
        stack.wait_heartbeat(30.0)
        stack.close_gcs()
        with open(output, "w") if output else nullcontext() as out:
            try:
                flight = groundstation(
                    "--connect", f"udpin:127.0.0.1:{stack.gcs_port}", "spiral", "--run",
                    "--depth", f"{depth:g}", *record, "--zenoh-endpoint", stack.zenoh,
                    stdout=subprocess.PIPE, stderr=out, timeout=timeout,
                )  # fmt: skip
                said = flight.stdout
                if flight.returncode != 0:
                    problems.append(f"groundstation spiral --run exited {flight.returncode}")
            except subprocess.TimeoutExpired as exc:
                said = exc.output.decode() if isinstance(exc.output, bytes) else exc.output or ""
                problems.append(f"still flying after {timeout:g} s of wall time: stopped")
            print(said, end="", file=out or sys.stdout, flush=True)
    finally:
        codes = {p.name: p.stop() for p in (autopilot, sim) if p is not None}
        if recorder is not None:
            time.sleep(1.0)  # what is still on the way reaches the recorder
            codes[recorder.name] = recorder.stop()
        stack.close()
    if not problems and f"spiral to {depth:g} m complete" not in said:
        problems.append("groundstation did not report the spiral complete")  # e.g. a signal
    problems += [f"{name} exited {code}" for name, code in codes.items() if code]
    published = published_counts(sim.output()) | published_counts(autopilot.output())
    return Flight(log, tuple(problems), published, time.monotonic() - wall)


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
