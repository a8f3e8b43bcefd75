"""The vehicle end of the ground-station link for tests: real UDP, real MAVLink 2 bytes.

A thread owns a UDP socket and a bare pymavlink MAVLink object and drives the real
MissionService and ParamService the way the autopilot loop does: every received message goes
to ``handle``, every loop pass calls ``tick``. Datagrams can be dropped (seeded) both ways to
make a lossy link. Arm, mode and mission start are answered minimally so that the client's
command path has a partner.
"""

from __future__ import annotations

import random
import select
import socket
import threading
import time
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission import MissionError
from autopilot.mavlink.mission_service import MissionService
from autopilot.mavlink.onboard import Onboard
from autopilot.state_dir import StateDir
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.signing import setup_signing
from auvlink.records import RawMissionItem
from auvlink.vehicle import load_vehicle


def free_udp_port() -> int:
    """A port nobody listens on right now (bound and released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def accept_all(items: list[RawMissionItem]) -> None:
    """A validator that takes every mission."""


def refuse_deep(items: list[RawMissionItem]) -> None:
    """A validator like the autopilot's: items deeper than 100 m cannot be flown."""
    for it in items:
        if it.z > 100:
            raise MissionError(mavlink.MAV_MISSION_INVALID_PARAM7, it.seq, "deeper than 100 m")


class _Wire:
    """The MAVLink object's file: sends datagrams to the ground station, dropping some."""

    def __init__(self, harness: VehicleHarness) -> None:
        self.harness = harness

    def write(self, buf: bytes) -> None:
        self.harness.sent += 1
        if self.harness.lossy():
            self.harness.dropped += 1
            return
        self.harness.sock.sendto(buf, self.harness.gcs)


class VehicleHarness(threading.Thread):
    """System 1, component 1 on 127.0.0.1, sending to the ground station at ``gcs_port``."""

    def __init__(
        self,
        gcs_port: int,
        *,
        validate=accept_all,
        param_path: Path | None = None,
        loss: float = 0.0,
        seed: int = 1,
        key: bytes | None = None,
        heartbeat_hz: float = 10.0,
        progress_step_s: float = 0.05,
        drop_incoming: dict[str, int] | None = None,
    ) -> None:
        super().__init__(daemon=True)
        self.gcs = ("127.0.0.1", gcs_port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.loss = loss
        self.drop_incoming = dict(drop_incoming or {})  # message type -> how many to drop
        self._rng = random.Random(seed)
        self.sent = self.dropped = 0
        self.mav = mavlink.MAVLink(_Wire(self), 1, 1)
        self.mav.robust_parsing = True
        if key is not None:
            setup_signing(self.mav, key)
        self.mission = MissionService(validate)
        self.state = StateDir(param_path.parent) if param_path is not None else None
        keep = self.state.save_params if self.state is not None else None
        self.params = Onboard.build(load_vehicle("auv"), on_params_stored=keep).params
        self.heartbeat_period = 1.0 / heartbeat_hz
        self.progress_step_s = progress_step_s
        self.armed = False
        self.custom_mode = Mode.MANUAL
        self.received: list[str] = []
        self.commands: list[tuple[int, int]] = []  # (command, confirmation)
        self._flying_since: float | None = None
        self._halt = threading.Event()

    def lossy(self) -> bool:
        return self.loss > 0 and self._rng.random() < self.loss

    def __enter__(self) -> VehicleHarness:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._halt.set()
        self.join(timeout=2)
        self.sock.close()
        if self.state is not None:
            self.state.close()

    def run(self) -> None:
        next_heartbeat = 0.0
        while not self._halt.is_set():
            readable, _, _ = select.select([self.sock], [], [], 0.002)
            now = time.monotonic()
            if readable:
                data, _ = self.sock.recvfrom(65535)
                if not self.lossy():
                    for msg in self.mav.parse_buffer(data) or []:
                        kind = msg.get_type()
                        if self.drop_incoming.get(kind, 0) > 0:
                            self.drop_incoming[kind] -= 1
                        elif kind != "BAD_DATA":
                            self.received.append(kind)
                            self._send(self._dispatch(msg, now))
            self._send(self.mission.tick(now) + self.params.tick(now) + self._progress(now))
            if now >= next_heartbeat:
                next_heartbeat = now + self.heartbeat_period
                self._send([self._heartbeat(), self.mission.mission_current()])

    def _send(self, messages: list) -> None:
        for msg in messages:
            self.mav.send(msg)

    def _heartbeat(self) -> mavlink.MAVLink_heartbeat_message:
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if self.armed:
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        return mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_SUBMARINE,
            mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
            base,
            self.custom_mode,
            mavlink.MAV_STATE_ACTIVE,
            3,
        )

    def _dispatch(self, msg: mavlink.MAVLink_message, now: float) -> list:
        out = self.mission.handle(msg, now) + self.params.handle(msg, now)
        if msg.get_type() == "COMMAND_LONG" and msg.target_system in (0, 1):
            out.append(self._command(msg, now))
        return out

    def _command(self, msg: mavlink.MAVLink_message, now: float) -> mavlink.MAVLink_message:
        self.commands.append((msg.command, msg.confirmation))
        result = mavlink.MAV_RESULT_ACCEPTED
        if msg.command == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            self.armed = msg.param1 == 1
        elif msg.command == mavlink.MAV_CMD_DO_SET_MODE:
            self.custom_mode = int(msg.param2)
        elif msg.command == mavlink.MAV_CMD_MISSION_START:
            if not self.mission.items or not self.armed:
                result = mavlink.MAV_RESULT_DENIED
            else:
                self.custom_mode = Mode.AUTO
                self.mission.set_current(0)
                self.mission.state = mavlink.MISSION_STATE_ACTIVE
                self._flying_since = now
        else:
            result = mavlink.MAV_RESULT_UNSUPPORTED
        return mavlink.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )

    def _progress(self, now: float) -> list:
        """A stand-in executor: one item reached per ``progress_step_s`` once started."""
        if self._flying_since is None or now - self._flying_since < self.progress_step_s:
            return []
        self._flying_since = now
        seq = self.mission.current
        out = [mavlink.MAVLink_mission_item_reached_message(seq)]
        if seq + 1 < len(self.mission.items):
            self.mission.current = seq + 1
        else:
            self.mission.state = mavlink.MISSION_STATE_COMPLETE
            self._flying_since = None
        return [*out, self.mission.mission_current()]
