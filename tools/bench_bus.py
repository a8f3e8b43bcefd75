"""Benchmark: the bus's CPU per control tick in a publishing process.

A tick's six records (the recorder benchmark's) go through ``BusPublisher`` as a lockstep
process sends them (50 ms batches, blocking), with nobody subscribed and with a subscriber
on ``auv/**`` in another session; the figure is the publishing thread's CPU time per tick
(its share of Zenoh's work included), best and median of ``--rounds`` rounds of 2000 ticks.
Thread CPU time hardly depends on what else the machine runs, unlike the lockstep pair's
wall-clock speed. With ``--baseline DIR`` each round runs alternately with another
checkout's code (DIR first on the import path), in fresh processes.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

TICKS = 2000


def measure(listen: bool, rounds: int) -> list[float]:
    """Seconds of thread CPU per tick, one figure per round (this process's code)."""
    import zenoh

    from auvlink.bus import BATCH_WINDOW_S, BusConfig, BusPublisher, open_bus
    from tools.bench_lockstep import SimClock
    from tools.bench_recorder import SIX, free_port, records

    endpoint = f"tcp/127.0.0.1:{free_port()}"
    per_tick = []
    with open_bus(BusConfig(endpoint=endpoint)) as bus:
        outside = SimClock(endpoint, 1).session if listen else None
        try:
            queue = zenoh.handlers.FifoChannel(1_000_000)
            sub = outside.declare_subscriber("auv/**", queue) if outside else None
            pub = BusPublisher(bus, 1, SIX, block=True, batch_window=BATCH_WINDOW_S)
            if listen and not pub.wait_matched(10.0):
                raise SystemExit("bench_bus: the subscriber was never matched")
            for _ in range(rounds):
                start = time.thread_time()
                for k in range(TICKS):
                    for record in records(k * 0.01):
                        pub.publish(record)
                per_tick.append((time.thread_time() - start) / TICKS)
                pub.flush()
                while sub is not None and sub.handler.try_recv() is not None:
                    pass
        finally:
            if outside is not None:
                outside.close()
    return per_tick


def run_tree(root: Path, listen: bool, rounds: int) -> list[float]:
    """``measure`` in a fresh process importing ``root``'s code."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [env.get("PYTHONPATH")])])
    done = subprocess.run(
        [sys.executable, "-P", __file__, "--measure", "listen" if listen else "nobody",
         str(rounds)],
        env=env, capture_output=True, text=True, timeout=600, check=True,
    )  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=15, help="rounds of 2000 ticks per run")
    ap.add_argument("--repeats", type=int, default=2, help="runs of each tree, alternated")
    ap.add_argument("--baseline", type=Path, metavar="DIR", help="another checkout to compare")
    ap.add_argument("--measure", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure[0] == "listen", int(args.measure[1]))))
        return
    trees = [("this tree", Path(__file__).resolve().parents[1])]
    if args.baseline is not None:
        trees.insert(0, (f"baseline {args.baseline}", args.baseline))
    got: dict[tuple[str, bool], list[float]] = {}
    for _ in range(args.repeats):
        for name, root in trees:
            for listen in (False, True):
                got.setdefault((name, listen), []).extend(run_tree(root, listen, args.rounds))
    for (name, listen), figures in got.items():
        print(
            f"{name}, {'a subscriber on auv/**' if listen else 'nobody subscribed'}: "
            f"{1e6 * min(figures):.1f} us of CPU per tick at best, median "
            f"{1e6 * statistics.median(figures):.1f} us ({len(figures)} rounds of {TICKS} ticks)"
        )


if __name__ == "__main__":
    main()
