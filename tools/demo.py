"""The main job: the paper's spiral flown by the whole stack in lockstep, logged and reviewed.

Starts `groundstation record`, `sitl --lockstep` and `autopilot --udp` as separate processes,
flies the spiral of eq. (36) with `groundstation spiral --run` (upload, arm, start, follow),
stops everything by signal, then writes the review: out/demo/spiral.mcap, out/demo/summary.txt
and PNG figures in out/demo/plots/.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

from tools.stack import BIN, Stack

OUT = Path("out/demo")


def groundstation(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "groundstation"), *args], text=True, **kwargs)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--depth", type=float, default=1000.0, help="spiral depth, m (default 1000)")
    ap.add_argument("--controller", choices=("ladrc", "pid"), default="ladrc")
    args = ap.parse_args()
    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    log = OUT / "spiral.mcap"
    stack = Stack(OUT)
    wall = time.monotonic()
    try:
        recorder = stack.recorder(
            log, "--meta", f"controller={args.controller}", "--meta", f"depth={args.depth:g}"
        )
        time.sleep(1.0)
        stack.sitl("--lockstep")
        stack.autopilot("--controller", args.controller)
        stack.wait_heartbeat(30.0)
        flight = groundstation(
            "--connect",
            f"udpin:127.0.0.1:{stack.gcs_port}",
            "spiral",
            "--run",
            "--depth",
            f"{args.depth:g}",
            "--wait",
            "20",
        )
    finally:
        for p in reversed(stack.processes):
            if p is not recorder:
                p.stop()
        time.sleep(1.0)
        recorder.stop()
        stack.close()
    wall = time.monotonic() - wall
    print(f"demo: flight exit {flight.returncode}, {wall:.0f} s wall; log {log}")
    summary = groundstation("log", "summary", str(log), capture_output=True)
    (OUT / "summary.txt").write_text(summary.stdout)
    print(summary.stdout)
    if summary.returncode != 0:
        print(summary.stderr, file=sys.stderr)
    plots = groundstation("log", "plot", str(log), "-o", str(OUT / "plots"))
    print(f"demo: summary in {OUT / 'summary.txt'}, figures in {OUT / 'plots'}")
    return flight.returncode or summary.returncode or plots.returncode


if __name__ == "__main__":
    sys.exit(main())
