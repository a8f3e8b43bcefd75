"""Real Zenoh sessions and real groundstation processes for the bus, recorder and log tests."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import zenoh

GROUNDSTATION = Path(sys.executable).with_name("groundstation")


def free_endpoint() -> str:
    """A loopback TCP endpoint nobody listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def outside_session(endpoint: str, mode: str = "peer") -> zenoh.Session:
    """A session as an outside tool opens it: default peer, multicast off, connect only."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps(mode))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    if mode != "client":
        cfg.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
    return zenoh.open(cfg)


def wait_for(predicate, timeout: float, period: float = 0.02) -> bool:
    """Poll ``predicate`` until true or ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(period)
    return True


def start_groundstation(*args: str) -> subprocess.Popen:
    """``groundstation ARGS`` as its own process (stderr captured)."""
    return subprocess.Popen(
        [str(GROUNDSTATION), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )


def stop(proc: subprocess.Popen, sig: int = signal.SIGTERM, timeout: float = 20.0) -> int:
    """Signal a process by its PID and wait for it; kills it if it does not exit in time."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise AssertionError(f"process {proc.pid} did not exit after signal {sig}") from None
