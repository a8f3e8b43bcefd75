"""Benchmark: the autopilot's real-time loop against the wall clock, with a real simulator.

Runs `sitl` (real time) and `autopilot --rate HZ` station-keeping for a while and prints the
autopilot's own timing statistics over the whole run: period p50/p99, lateness p99 (start
time past the absolute deadline), compute time, overruns. Targets at 100 Hz for 5 minutes:
lateness p99 under 1 ms, overruns under 0.1 %; 500 Hz must run. ``--record`` runs
`groundstation record` on the bus meanwhile (and checks that it lost nothing).
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path

from mcap.reader import make_reader

from tools.scenario_table import lost_messages
from tools.stack import Stack, published_counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--rate", type=float, action="append", help="control rate(s), Hz")
    ap.add_argument("--record", action="store_true", help="record the bus meanwhile")
    args = ap.parse_args()
    for rate in args.rate or [100.0, 500.0]:
        tmp = Path(tempfile.mkdtemp(prefix="bench-rt-"))
        stack = Stack(tmp)
        try:
            if args.record:
                stack.recorder(tmp / "bench.mcap")
                stack.wait_bus()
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
        if args.record:
            print(f"\r{rate:g} Hz: {_recording_check(tmp / 'bench.mcap', stack)}")
        line = next(ln for ln in autopilot.output().splitlines() if "period" in ln)
        stats = re.sub(r"; fixes.*", "", line.removeprefix("autopilot: "))
        m = re.search(r"overruns (\d+)/(\d+)", line)
        share = 100.0 * int(m.group(1)) / max(1, int(m.group(2)))
        print(f"\r{rate:g} Hz for {args.seconds:g} s: {stats} ({share:.3f} % overruns)")


def _recording_check(path: Path, stack: Stack) -> str:
    """The recording's count per topic against what the two processes say they published."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    logged = {
        summary.channels[channel].topic.split("/", 2)[2]: n
        for channel, n in summary.statistics.channel_message_counts.items()
    }
    published: dict[str, int] = {}
    for process in stack.processes[1:]:
        published |= published_counts(process.output())
    lost = lost_messages(published, logged)
    return f"recorded {sum(logged.values())} messages of {sum(published.values())} published; " + (
        "nothing lost" if not lost else f"LOST (topic, published, logged): {lost}"
    )


if __name__ == "__main__":
    main()
