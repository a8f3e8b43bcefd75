"""Benchmark: the log tools' own MCAP walk against the mcap library's reader, same run, same file.

``groundstation log`` reads a recording with a hand-written walk of the records
(groundstation/logreview/reader.py). The alternative is mcap's ``NonSeekingReader`` (the one
reader of the library that reads a file without its summary, as killed recordings are):
its messages handed to the same per-channel batches and column decoding, so the two differ only
in how the bytes become (channel, times, payload). Both are timed alternately (best of
``--repeat``: this VM's speed drifts) on one file and must agree on every topic's count; the
ratio printed is library time over hand-written time. The default file is the one `make demo`
leaves: a real recording of the spiral.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

from mcap.reader import NonSeekingReader

from groundstation.logreview import reader
from groundstation.logreview.columns import merge

DEMO_LOG = Path("out/demo/spiral.mcap")


def read_with_mcap_library(path: Path) -> dict[str, int]:
    """Every JSON channel's columns built from mcap's reader; messages per topic."""
    batches = reader._Batches(frozenset())
    topics: dict[int, str] = {}
    with open(path, "rb") as f:
        for _, channel, message in NonSeekingReader(f, record_size_limit=None).iter_messages():
            if channel.id not in topics:
                batches.flush()
                topics[channel.id] = channel.topic
            batches.message(channel.id, message.log_time, message.publish_time, message.data)
    series = {topics[cid]: merge(topics[cid], [p]) for cid, p in batches.parts().items()}
    return {key: len(s) for key, s in series.items()}


def read_with_log_tools(path: Path) -> dict[str, int]:
    """The log tools' reader; messages per topic."""
    return {key: len(s) for key, s in reader.read_log(path).series.items()}


def best_of(repeat: int, runs: dict[str, Callable[[], dict[str, int]]]) -> dict[str, float]:
    """Seconds of each run, the best of ``repeat`` alternating rounds."""
    times = {name: float("inf") for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name] = min(times[name], time.perf_counter() - start)
    return times


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", type=Path, default=DEMO_LOG, help="an MCAP recording")
    ap.add_argument("--repeat", type=int, default=5, help="rounds (default 5)")
    args = ap.parse_args()
    if not args.file.is_file():
        print(f"bench_log_reader: {args.file} not found (`make demo` writes it)", file=sys.stderr)
        return 2
    ours, library = read_with_log_tools(args.file), read_with_mcap_library(args.file)
    if ours != library:
        print(f"bench_log_reader: the readers disagree: {ours} vs {library}", file=sys.stderr)
        return 1
    runs = {
        "log tools' walk": lambda: read_with_log_tools(args.file),
        "mcap NonSeekingReader": lambda: read_with_mcap_library(args.file),
    }
    times = best_of(args.repeat, runs)
    size = args.file.stat().st_size
    print(f"{args.file}: {size / 1e6:.2f} MB, {sum(ours.values())} messages, {len(ours)} topics")
    for name, seconds in times.items():
        print(f"  {name:24s} {seconds * 1e3:8.1f} ms")
    ratio = times["mcap NonSeekingReader"] / times["log tools' walk"]
    print(f"  mcap library / log tools: {ratio:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
