"""Benchmark the recorder and the log summary; prints the figures.

1. Recorder throughput: `groundstation record` runs as its own process; a publisher process
   sends the six topics at a target total rate (default 60,000 msg/s, a lockstep run at 100x)
   for a few seconds; the recording is then stopped by SIGTERM and read back: every message
   must be there. The recorder's CPU time while the messages came (its start-up excluded),
   per message, is the figure that carries over between machines and loads.
2. Summary time of a synthetic 1-hour, 100 Hz, six-topic log (~2.2 million messages).

    .venv/bin/python tools/bench_recorder.py [--rate 60000] [--seconds 5] [--hours 1]
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mcap.reader import make_reader

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import (
    ControlCommand,
    ControlDisturbance,
    ControlSetpoint,
    NavEstimate,
    SimTruth,
    VehicleStatus,
)
from tools.bench_lockstep import cpu_seconds

ROOT = Path(__file__).resolve().parents[1]
GROUNDSTATION = Path(sys.executable).with_name("groundstation")
SIX = (SimTruth, NavEstimate, ControlSetpoint, ControlDisturbance, ControlCommand, VehicleStatus)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def records(t: float) -> list:
    """One control tick's six records."""
    return [
        SimTruth(t, 1.0, 2.0, 3.0, 0.5, 0.1, 0.0, 0.01, 0.0),
        NavEstimate(t, 1.0, 2.0, 3.0, 0.5, 0.1, 0.0, 0.01, float("nan")),
        ControlSetpoint(t, 1.0, 2.0, 3.0, 0.5, 0.1, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0),
        ControlDisturbance(t, 0.1, 0.2, 0.3, 0.0),
        ControlCommand(t, 10.0, 20.0, 30.0, 1.0, (0.1,) * 8, False),
        VehicleStatus(t, "AUTO", 3, True, 1, "", 10.0, 10.5, 0),
    ]


def publish(endpoint: str, rate: float, seconds: float) -> None:
    """Publisher process: ticks of six records, paced to ``rate`` messages per second."""
    bus = open_bus(BusConfig(connect=(endpoint,)))
    try:
        pub = BusPublisher(bus, 1, SIX)
        if not pub.wait_matched(10.0):
            raise SystemExit("no recorder matched")
        ticks = int(rate * seconds / len(SIX))
        start = time.perf_counter()
        for k in range(ticks):
            for r in records(k * 0.01):
                pub.publish(r)
            lag = start + (k + 1) * len(SIX) / rate - time.perf_counter()
            if lag > 0.002:
                time.sleep(lag)
        elapsed = time.perf_counter() - start
        print(f"{ticks * len(SIX)} {elapsed:.3f}", flush=True)
        time.sleep(0.5)
    finally:
        bus.close()


def bench_recorder(rate: float, seconds: float) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mcap"
        rec = subprocess.Popen(
            [str(GROUNDSTATION), "record", "-o", str(out), "--zenoh-endpoint", endpoint],
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(1.5)
        cpu_before = cpu_seconds(rec.pid)
        pub = subprocess.run(
            [
                sys.executable,
                "-m",
                "tools.bench_recorder",
                "--publisher",
                endpoint,
                str(rate),
                str(seconds),
            ],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
        )
        sent, elapsed = pub.stdout.split()
        sent, elapsed = int(sent), float(elapsed)
        time.sleep(1.0)
        cpu = cpu_seconds(rec.pid) - cpu_before
        rec.send_signal(signal.SIGTERM)
        rec.wait(timeout=60)
        with open(out, "rb") as f:
            stats = make_reader(f).get_summary().statistics
        got = stats.message_count
        print(
            f"recorder: sent {sent} messages in {elapsed:.2f} s ({sent / elapsed:,.0f} msg/s "
            f"offered, target {rate:,.0f}); recorded {got}; lost {sent - got} "
            f"({100 * (sent - got) / sent:.3f} %); file {out.stat().st_size / 1e6:.1f} MB; "
            f"the recorder's CPU {1e6 * cpu / sent:.2f} us per message"
        )


def bench_summary(hours: float) -> None:
    from groundstation.logreview.summary import summarize
    from groundstation.logreview.synthetic import write_synthetic_log

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "synthetic.mcap"
        t0 = time.perf_counter()
        n = write_synthetic_log(path, duration=3600 * hours, rate=100.0)
        t1 = time.perf_counter()
        summary = summarize(path)
        t2 = time.perf_counter()
        print(
            f"summary: {n:,} messages ({hours:g} h at 100 Hz, six topics, "
            f"{path.stat().st_size / 1e6:.0f} MB) summarised in {t2 - t1:.2f} s "
            f"(written in {t1 - t0:.1f} s); {summary.messages:,} messages counted; "
            f"{os.cpu_count()} cores"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rate", type=float, default=60_000.0, help="messages per second")
    parser.add_argument("--seconds", type=float, default=5.0, help="publishing time")
    parser.add_argument("--hours", type=float, default=1.0, help="synthetic log length")
    parser.add_argument("--skip-summary", action="store_true")
    parser.add_argument("--skip-recorder", action="store_true")
    parser.add_argument(
        "--publisher", nargs=3, metavar=("ENDPOINT", "RATE", "SECONDS"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.publisher:
        endpoint, rate, seconds = args.publisher
        publish(endpoint, float(rate), float(seconds))
        return 0
    if not args.skip_recorder:
        bench_recorder(args.rate, args.seconds)
    if not args.skip_summary:
        bench_summary(args.hours)
    return 0


if __name__ == "__main__":
    sys.exit(main())
