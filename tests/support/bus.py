"""Real Zenoh sessions on loopback for the bus, recorder and process tests."""

from __future__ import annotations

import json
import socket
import threading
import time

import zenoh


def free_endpoint() -> str:
    """A loopback TCP endpoint nobody listens on right now (bound to port 0, released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def outside_session(endpoint: str, mode: str = "peer") -> zenoh.Session:
    """A session as an outside tool opens it: default peer, multicast off, connect only (it
    retries until something listens there, so it may start first)."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps(mode))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    if mode != "client":
        cfg.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
    return zenoh.open(cfg)


def wait_for(predicate, timeout: float, period: float = 0.02) -> bool:
    """Poll ``predicate`` until true or ``timeout`` s (a timeout, never a measured duration)."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(period)
    return True


class Inbox:
    """Collects (key, payload) from a subscriber callback (Zenoh calls it from its threads)."""

    def __init__(self) -> None:
        self.items: list[tuple[str, bytes]] = []
        self.lock = threading.Lock()

    def __call__(self, s) -> None:
        with self.lock:
            self.items.append((str(s.key_expr), s.payload.to_bytes()))

    def keys(self) -> set[str]:
        with self.lock:
            return {k for k, _ in self.items}

    def count(self, key: str) -> int:
        with self.lock:
            return sum(k == key for k, _ in self.items)
