"""A Zenoh router process from a config file, for the fleet tests: ``python -m
tests.zenoh_router CONFIG.json5``.

On a real host this is zenohd's job (``zenohd -c CONFIG.json5``, with the same file; see
docs/campaigns.md); zenohd is not a Python package, and a Python session in router mode routes
the same way. Runs until SIGINT or SIGTERM, then closes its session and exits 0.
"""

from __future__ import annotations

import signal
import sys
import threading

import zenoh


def main(argv: list[str]) -> int:
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    session = zenoh.open(zenoh.Config.from_file(argv[0]))
    try:
        print(f"router {session.info.zid()} up", flush=True)
        stop.wait()
    finally:
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
