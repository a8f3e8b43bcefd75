"""Benchmark: the autopilot's real-time loop against the wall clock, with a real simulator.

Runs `sitl` (real time) and `autopilot --rate HZ` station-keeping for a while and prints the
autopilot's own timing statistics over the whole run: period p50/p99, lateness p99 (start
time past the absolute deadline), compute time, overruns. Targets at 100 Hz for 5 minutes:
lateness p99 under 1 ms, overruns under 0.1 %; 500 Hz must run. ``--record`` runs
`groundstation record` on the bus meanwhile (and checks that it lost nothing).
``--param-flood RATE`` runs each rate twice, one stack after the other: quiet, then with a
second ground station sending RATE valid PARAM_SETs a second at the autopilot's ground link;
under the flood the lateness p99 must stay below one control period (the ground link's budget,
autopilot/ground_inbox.py).
"""

from __future__ import annotations

import argparse
import re
import shutil
import socket
import tempfile
import threading
import time
from pathlib import Path

from mcap.reader import make_reader
from pymavlink.dialects.v20 import common as mavlink

from tools.scenario_table import lost_messages
from tools.stack import Stack, published_counts

FLOOD_BATCH_S = 0.01
"""The flood leaves in batches this far apart (a sleep per message cannot keep 5000/s)."""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--rate", type=float, action="append", help="control rate(s), Hz")
    ap.add_argument("--record", action="store_true", help="record the bus meanwhile")
    ap.add_argument(
        "--param-flood",
        type=float,
        metavar="RATE",
        help="also run each rate under RATE PARAM_SETs a second from a second ground station",
    )
    args = ap.parse_args()
    floods = [0.0] + ([args.param_flood] if args.param_flood else [])
    for rate in args.rate or [100.0, 500.0]:
        for flood in floods:
            label = f"{rate:g} Hz" + (f", PARAM_SET flood {flood:g}/s" if flood else "")
            print(f"\r{label} for {args.seconds:g} s: {_run(args, rate, flood, label)}")


def _run(args: argparse.Namespace, rate: float, flood: float, label: str) -> str:
    """One stack at ``rate`` for ``args.seconds``: the autopilot's timing line."""
    tmp = Path(tempfile.mkdtemp(prefix="bench-rt-"))
    stack = Stack(tmp)
    stop = threading.Event()
    flooder = None
    try:
        if args.record:
            stack.recorder(tmp / "bench.mcap")
            stack.wait_bus()
        stack.sitl()
        autopilot = stack.autopilot("--rate", str(rate))
        stack.wait_heartbeat()
        stack.set_mode(16)
        stack.arm()
        if flood:
            target = next(iter(stack.gcs().clients))  # the autopilot's ground-link socket
            flooder = threading.Thread(target=_flood, args=(target, stack.sysid, flood, stop))
            flooder.start()
        end = time.time() + args.seconds
        while time.time() < end:
            stack.send_gcs_heartbeat()
            print(f"\r{label}: {end - time.time():5.0f} s left", end="", flush=True)
            time.sleep(1.0)
    finally:
        stop.set()
        if flooder is not None:
            flooder.join()
        stack.close()
    recorded = f"; {_recording_check(tmp / 'bench.mcap', stack)}" if args.record else ""
    line = next(ln for ln in autopilot.output().splitlines() if "period" in ln)
    stats = re.sub(r"; fixes.*", "", line.removeprefix("autopilot: "))
    m = re.search(r"overruns (\d+)/(\d+)", line)
    share = 100.0 * int(m.group(1)) / max(1, int(m.group(2)))
    shutil.rmtree(tmp, ignore_errors=True)
    backlog = re.search(r"ground link deferred \d+ dropped \d+", line)
    extra = f", {backlog.group(0)}" if flood and backlog else ""
    return f"{stats} ({share:.3f} % overruns{extra}){recorded}"


def _flood(target: tuple[str, int], sysid: int, rate: float, stop: threading.Event) -> None:
    """PARAM_SETs at ``rate`` a second from another ground station (system 254), each one a
    valid change (FS_GCS_TIMEOUT between 5 and 6 s), until ``stop``."""
    sender = mavlink.MAVLink(None, srcSystem=254, srcComponent=190)
    per_batch = max(1, round(rate * FLOOD_BATCH_S))
    sent = 0
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        start = time.monotonic()
        while not stop.is_set():
            for _ in range(per_batch):
                value = 5.0 + sent % 2
                msg = sender.param_set_encode(sysid, 1, b"FS_GCS_TIMEOUT", value, 9)
                sock.sendto(msg.pack(sender), target)
                sent += 1
            time.sleep(max(0.0, start + sent / rate - time.monotonic()))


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
