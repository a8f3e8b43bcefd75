"""Real `sitl` and `autopilot` processes, and a pymavlink ground station to talk to them.

Used by the tests, the benchmarks and the demo job.

Each stack claims its own ``--instance`` (auvlink/instances.py), so that ports, system ids and
Zenoh endpoints never collide between tests, concurrent test runs and benchmarks. Processes
are started by PID and stopped by signal.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

from auvlink import instances  # noqa: E402

BIN = Path(sys.executable).parent


def published_counts(output: str) -> dict[str, int]:
    """Messages per bus topic that a process says it published: the ``published <topic> <n>,
    ...`` part of its exit line (the last line that has one); empty if there is none."""
    lines = [line for line in output.splitlines() if "published " in line]
    if not lines:
        return {}
    tail = lines[-1].split("published ", 1)[1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"([a-z_/]+) (\d+)", tail)}


class Process:
    """A console script run as a child process, its stderr kept in a file."""

    def __init__(self, name: str, args: list[str], log_dir: Path) -> None:
        self.name = name
        self.log_path = log_dir / f"{name}-{time.monotonic_ns()}.log"
        self._log = open(self.log_path, "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen(
            [str(BIN / name), *args],
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )

    @property
    def pid(self) -> int:
        return self.proc.pid

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, sig: int = signal.SIGTERM, timeout: float = 10.0) -> int:
        if self.alive():
            os.kill(self.pid, sig)
        try:
            code = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait(5)
        self._log.close()
        return code

    def output(self) -> str:
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text()


class Stack:
    """One simulated vehicle: simulator, autopilot and ground-station link on an instance."""

    def __init__(self, tmp: Path, instance: int | None = None) -> None:
        self.tmp = tmp
        self._claim = instances.claim(instance)
        self.instance = self._claim.instance
        self.sim_port = instances.sim_port(self.instance)
        self.gcs_port = instances.gcs_port(self.instance)
        self.state_dir = tmp / f"state-{self.instance}"
        self.zenoh = instances.zenoh_endpoint(self.instance)
        """Each stack its own Zenoh rendezvous, so stacks of parallel tests never mix."""
        self.processes: list[Process] = []
        self._gcs = None

    def sitl(self, *extra: str) -> Process:
        p = Process(
            "sitl",
            [
                "--vehicle",
                "auv",
                "--instance",
                str(self.instance),
                "--zenoh-endpoint",
                self.zenoh,
                *extra,
            ],
            self.tmp,
        )
        self.processes.append(p)
        return p

    def autopilot(self, *extra: str) -> Process:
        p = Process(
            "autopilot",
            [
                "--udp",
                "--instance",
                str(self.instance),
                "--state-dir",
                str(self.state_dir),
                "--zenoh-endpoint",
                self.zenoh,
                *extra,
            ],
            self.tmp,
        )
        self.processes.append(p)
        return p

    def recorder(self, path: Path, *extra: str) -> Process:
        """`groundstation record` on this stack's bus."""
        p = Process(
            "groundstation",
            ["record", "-o", str(path), "--zenoh-endpoint", self.zenoh, *extra],
            self.tmp,
        )
        self.processes.append(p)
        return p

    def wait_bus(self, timeout: float = 10.0) -> None:
        """Wait until something listens on this stack's Zenoh rendezvous (the first process
        there, e.g. a recorder started first, is the router)."""
        host, port = self.zenoh.removeprefix("tcp/").rsplit(":", 1)
        deadline = time.monotonic() + timeout
        while True:
            try:
                socket.create_connection((host, int(port)), timeout=0.2).close()
                return
            except OSError:
                if time.monotonic() > deadline:
                    raise AssertionError(f"nothing listens on {self.zenoh}") from None
                time.sleep(0.05)

    def gcs(self):
        """A pymavlink connection listening where the autopilot sends (udpin)."""
        if self._gcs is None:
            self._gcs = mavutil.mavlink_connection(
                f"udpin:127.0.0.1:{self.gcs_port}", source_system=255
            )
        return self._gcs

    def wait_heartbeat(self, timeout: float = 15.0):
        m = self.gcs()
        msg = m.wait_heartbeat(timeout=timeout)
        assert msg is not None, "no HEARTBEAT from the autopilot"
        return msg

    def send_gcs_heartbeat(self) -> None:
        self.gcs().mav.heartbeat_send(
            mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
        )

    def command(self, command: int, *params: float, timeout: float = 5.0):
        """COMMAND_LONG, resent until its COMMAND_ACK arrives; returns the ACK."""
        m = self.gcs()
        p = list(params) + [0.0] * (7 - len(params))
        deadline = time.time() + timeout
        confirmation = 0
        while time.time() < deadline:
            m.mav.command_long_send(self.sysid, 1, command, confirmation, *p)
            ack = m.recv_match(type="COMMAND_ACK", blocking=True, timeout=0.5)
            if ack is not None and ack.command == command:
                return ack
            confirmation += 1
        raise AssertionError(f"no COMMAND_ACK for command {command}")

    @property
    def sysid(self) -> int:
        return 1 + self.instance

    def set_mode(self, mode: int):
        return self.command(
            mavutil.mavlink.MAV_CMD_DO_SET_MODE,
            mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            mode,
        )

    def arm(self, timeout: float = 10.0):
        """Arm, retrying while the autopilot refuses for want of a first fix."""
        deadline = time.time() + timeout
        while True:
            ack = self.command(mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            if ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED or time.time() > deadline:
                return ack
            time.sleep(0.2)

    def sim_time(self, timeout: float = 5.0) -> float:
        """The newest simulation time the autopilot reports (LOCAL_POSITION_NED), seconds."""
        msg = self.recv("LOCAL_POSITION_NED", timeout)
        if msg is None:
            raise AssertionError("no telemetry from the autopilot")
        m = self.gcs()
        while (newer := m.recv_match(type="LOCAL_POSITION_NED", blocking=False)) is not None:
            msg = newer
        return msg.time_boot_ms / 1000.0

    def recv(self, kind: str, timeout: float = 5.0, condition=None):
        """The next message of a type (that meets ``condition``) within ``timeout``."""
        m = self.gcs()
        deadline = time.time() + timeout
        while time.time() < deadline:
            msg = m.recv_match(type=kind, blocking=True, timeout=0.2)
            if msg is not None and (condition is None or condition(msg)):
                return msg
        return None

    def close_gcs(self) -> None:
        """Free the ground-station port, e.g. for a `groundstation` process to listen there."""
        if self._gcs is not None:
            self._gcs.close()
            self._gcs = None

    def close(self) -> None:
        """Stop the processes, the last started first: a recorder started before the vehicle
        stops after it and gets everything it published."""
        for p in reversed(self.processes):
            p.stop()
        self.close_gcs()
        self._claim.release()
