"""Real `sitl`, `autopilot` and `groundstation` processes: started by PID, stopped by signal.

What the campaign command re-flies its worst runs with (``campaign run --stack``), and what the
tests, the benchmarks and the demo job start stacks with (tools/stack.py).

Each stack claims its own ``--instance`` (auvlink/instances.py), so that ports, system ids and
Zenoh endpoints never collide between tests, concurrent test runs, benchmarks and campaigns.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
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

    def __init__(self, tmp: Path, instance: int | None = None, nav: str = "ideal") -> None:
        self.tmp = tmp
        self.nav = nav
        """The simulator's ``--nav``: "ideal" (the true pose, as the tests fly by default) or
        "sensors"."""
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
                "--nav",
                self.nav,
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

    def drain(self) -> int:
        """Throw away what has already arrived (a killed process's last messages); how many."""
        m, n = self.gcs(), 0
        while m.recv_match(blocking=False) is not None:
            n += 1
        return n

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


def groundstation(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "groundstation"), *args], text=True, **kwargs)


@dataclass(frozen=True)
class Flight:
    """One lockstep spiral flown by the real processes, and what they said when they stopped."""

    log: Path
    problems: tuple[str, ...]
    """Why the flight did not complete (the mission or a process): empty if it did."""
    published: dict[str, int]
    """Messages per topic that sitl and autopilot say they published (their exit lines)."""
    wall_s: float

    @property
    def completed(self) -> bool:
        return not self.problems


def fly_spiral(
    folder: Path,
    controller: str,
    depth: float,
    sitl_args: Sequence[str] = (),
    *,
    whole_run: bool = False,
    output: Path | None = None,
    timeout: float | None = None,
    params: Mapping[str, float] | None = None,
) -> Flight:
    """Fly the spiral to ``depth`` in lockstep with ``autopilot --controller controller``;
    the log is ``folder/flight.mcap``.

    By default `groundstation spiral --run --record` records the flight. With ``whole_run``,
    `groundstation record` is started before the processes and stopped after them instead, so
    the log holds everything they published and can be checked against their exit lines.
    With ``output``, the ground station's progress goes to that file, not the terminal. A
    flight still going after ``timeout`` wall seconds is stopped and did not complete.
    """
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / "flight.mcap"
    stack = Stack(folder)
    recorder = stack.recorder(log, "--force") if whole_run else None
    record = () if whole_run else ("--record", str(log), "--force")
    wall = time.monotonic()
    sim = autopilot = None
    problems: list[str] = []
    said = ""
    try:
        if recorder is not None:
            stack.wait_bus()
            time.sleep(0.5)  # the recorder subscribes just after its session opens
        sim = stack.sitl("--lockstep", *sitl_args)
        autopilot = stack.autopilot("--controller", controller)
        stack.wait_heartbeat(30.0)
        stack.close_gcs()
        connect = ("--connect", f"udpin:127.0.0.1:{stack.gcs_port}")
        with open(output, "w") if output else nullcontext() as out:
            for name, value in (params or {}).items():
                done = groundstation(
                    *connect, "param", "set", name, f"{value!r}", stdout=out, stderr=out
                )
                if done.returncode != 0:
                    problems.append(
                        f"groundstation param set {name} {value!r} exited {done.returncode}"
                    )
            try:
                flight = groundstation(
                    *connect, "spiral", "--run",
                    "--depth", f"{depth:g}", *record, "--zenoh-endpoint", stack.zenoh,
                    stdout=subprocess.PIPE, stderr=out, timeout=timeout,
                )  # fmt: skip
                said = flight.stdout
                if flight.returncode != 0:
                    problems.append(f"groundstation spiral --run exited {flight.returncode}")
            except subprocess.TimeoutExpired as exc:
                said = exc.output.decode() if isinstance(exc.output, bytes) else exc.output or ""
                problems.append(f"still flying after {timeout:g} s of wall time: stopped")
            print(said, end="", file=out or sys.stdout, flush=True)
    finally:
        codes = {p.name: p.stop() for p in (autopilot, sim) if p is not None}
        if recorder is not None:
            time.sleep(1.0)  # what is still on the way reaches the recorder
            codes[recorder.name] = recorder.stop()
        stack.close()
    if not problems and f"spiral to {depth:g} m complete" not in said:
        problems.append("groundstation did not report the spiral complete")  # e.g. a signal
    problems += [f"{name} exited {code}" for name, code in codes.items() if code]
    published = published_counts(sim.output()) | published_counts(autopilot.output())
    return Flight(log, tuple(problems), published, time.monotonic() - wall)
