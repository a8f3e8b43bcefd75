"""Vehicle instances claimed across processes, so that test runs, benchmarks, campaigns and the
demo can share one machine.

An instance N owns the simulator port 4560 + 10 N, the ground-station port 14550 + 10 N, the
Zenoh rendezvous tcp/127.0.0.1:17000 + N (instance 0: the defaults, 7447) and system id
1 + N. A claim is an exclusive ``flock`` on a file of its own in the temporary directory,
held until released or until the claiming process exits (the kernel drops it even after a
SIGKILL), and taken only while those ports are free.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

FIRST, LAST = 20, 199
"""Instances handed out when none is asked for: below are the defaults and hand-started
vehicles, above the system ids stop (255) before the ports would reach 17000."""
LOCK_DIR = Path(tempfile.gettempdir()) / "auv-ladrc-instances"


def sim_port(instance: int) -> int:
    return 4560 + 10 * instance


def gcs_port(instance: int) -> int:
    return 14550 + 10 * instance


def zenoh_endpoint(instance: int) -> str:
    return f"tcp/127.0.0.1:{7447 if instance == 0 else 17000 + instance}"


def _free(kind: int, port: int) -> bool:
    with socket.socket(socket.AF_INET, kind) as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def ports_free(instance: int) -> bool:
    """True when nothing holds the instance's ports on loopback right now."""
    tcp = int(zenoh_endpoint(instance).rsplit(":", 1)[1])
    return (
        _free(socket.SOCK_DGRAM, sim_port(instance))
        and _free(socket.SOCK_DGRAM, gcs_port(instance))
        and _free(socket.SOCK_STREAM, tcp)
    )


@dataclass
class Claim:
    """An instance held by this process until ``release``."""

    instance: int
    _fd: int

    def release(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


def _try(instance: int) -> Claim | None:
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    fd = os.open(LOCK_DIR / f"{instance}.lock", os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    if not ports_free(instance):
        os.close(fd)
        return None
    return Claim(instance, fd)


def claim(instance: int | None = None, timeout: float = 60.0) -> Claim:
    """A free instance (any, or the one asked for, waiting up to ``timeout`` for it)."""
    deadline = time.monotonic() + timeout
    while True:
        candidates = [instance] if instance is not None else range(FIRST, LAST + 1)
        for n in candidates:
            got = _try(n)
            if got is not None:
                return got
        if time.monotonic() > deadline:
            wanted = f"instance {instance}" if instance is not None else "a free instance"
            raise RuntimeError(f"{wanted}: all taken for {timeout:g} s")
        time.sleep(0.2)


@contextlib.contextmanager
def claimed(instance: int | None = None, timeout: float = 60.0):
    """``claim`` as a context: the instance number, released on exit."""
    c = claim(instance, timeout)
    try:
        yield c.instance
    finally:
        c.release()
