"""The console scripts as a user runs them: started by PID, stopped by signal."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import psutil

from auvlink.instances import claimed, zenoh_endpoint
from tools.stack import BIN


def instance_tcp_port(instance: int) -> int:
    """The TCP port on 127.0.0.1 a claimed instance owns: its Zenoh port (17000 + N), free for
    another listener of a test that flies no vehicle on that instance."""
    return int(zenoh_endpoint(instance).rsplit(":", 1)[1])


@contextlib.contextmanager
def claimed_tcp_port() -> Iterator[int]:
    """A TCP port for a process of a test to listen on, claimed through auvlink/instances.py so
    that no other test run, benchmark or vehicle takes it meanwhile (a port the system hands
    out and this process lets go is anyone's until the test's process binds it)."""
    with claimed() as instance:
        yield instance_tcp_port(instance)


def tcp_listening(port: int) -> bool:
    """Whether something accepts TCP connections on 127.0.0.1:``port``."""
    try:
        socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
        return True
    except OSError:
        return False


def listening_addresses(pids: set[int]) -> set[str]:
    """The IP addresses on which these processes accept TCP connections."""
    return {
        c.laddr.ip
        for c in psutil.net_connections("tcp")
        if c.status == psutil.CONN_LISTEN and c.pid in pids
    }


def run(command: str, *args, timeout: float = 120, cwd: Path | None = None):
    """``command ARGS`` to its end: the CompletedProcess, stdout and stderr as text."""
    return subprocess.run(
        [str(BIN / command), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
    )


def groundstation(stack, *args, signing_key: Path | None = None, timeout: float = 240):
    """A `groundstation` command run to its end against the stack's vehicle."""
    key = ["--signing-key", signing_key] if signing_key is not None else []
    return run(
        "groundstation",
        "--connect",
        f"udpin:127.0.0.1:{stack.gcs_port}",
        *key,
        *args,
        timeout=timeout,
    )


def start(command: str, *args) -> subprocess.Popen:
    """``command ARGS`` as its own process, stdout and stderr kept for ``communicate``."""
    return subprocess.Popen(
        [str(BIN / command), *map(str, args)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )


def stop(proc: subprocess.Popen, sig: int = signal.SIGTERM, timeout: float = 20.0) -> int:
    """Signal a process by its PID and wait for it; kill it if it does not exit in time."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise AssertionError(f"process {proc.pid} did not exit after signal {sig}") from None


def catches(pid: int, sig: signal.Signals) -> bool:
    """True once process ``pid`` has a handler of its own for ``sig`` (SigCgt in /proc): a
    signal sent before then meets Python's default (a traceback from SIGINT, death by SIGTERM)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False


def wait_until_it_catches(pid: int, sig: signal.Signals, timeout: float = 30.0) -> None:
    """Wait until process ``pid`` handles ``sig`` itself (its start-up is over)."""
    deadline = time.monotonic() + timeout
    while not catches(pid, sig):
        if time.monotonic() > deadline:
            raise AssertionError(f"process {pid} installed no handler for {sig.name}")
        time.sleep(0.05)
