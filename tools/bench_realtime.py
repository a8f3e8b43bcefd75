"""Benchmark: the autopilot's real-time loop against the wall clock, with a real simulator.

Runs `sitl` (real time) and `autopilot --rate HZ` station-keeping for a while and prints the
autopilot's own timing statistics over the whole run: period p50/p99, lateness p99 (start
time past the absolute deadline), compute time, overruns. Targets at 100 Hz for 5 minutes:
lateness p99 under 1 ms, overruns under 0.1 %; 500 Hz must run.
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path

from tools.stack import Stack


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--rate", type=float, action="append", help="control rate(s), Hz")
    args = ap.parse_args()
    for rate in args.rate or [100.0, 500.0]:
        stack = Stack(Path(tempfile.mkdtemp(prefix="bench-rt-")))
        try:
            stack.sitl()
            autopilot = stack.autopilot("--rate", str(rate))
            stack.wait_heartbeat()
            stack.set_mode(16)
            stack.arm()
            end = time.time() + args.seconds
            while time.time() < end:
                stack.send_gcs_heartbeat()
                print(f"\r{rate:g} Hz: {end - time.time():5.0f} s left", end="", flush=True)
                time.sleep(1.0)
        finally:
            stack.close()
        line = next(ln for ln in autopilot.output().splitlines() if "period" in ln)
        stats = re.sub(r"; fixes.*", "", line.removeprefix("autopilot: "))
        m = re.search(r"overruns (\d+)/(\d+)", line)
        share = 100.0 * int(m.group(1)) / max(1, int(m.group(2)))
        print(f"\r{rate:g} Hz for {args.seconds:g} s: {stats} ({share:.3f} % overruns)")


if __name__ == "__main__":
    main()
