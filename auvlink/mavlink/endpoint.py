"""MAVLink 2 over our own UDP sockets: a bare pymavlink parser, no mavutil on the hot path.

``mavutil.mavlink_connection`` plus ``recv_match`` costs ~150 us a round trip here, a bare
``MAVLink`` object over a non-blocking socket ~60 us (measured here), and lockstep at 100x has
about 100 us for the whole exchange. An endpoint counts what it drops: datagrams with no
message whose CRC (and signature, with signing on) checks, and frames cut off by the end of
their datagram, without ever raising into the loop. It parses ArduPilot's dialect
(ardupilotmega, common included), as ArduSub does: the DVL's VISION_POSITION_DELTA and
EKF_STATUS_REPORT are defined there.
"""

from __future__ import annotations

import os
import select
import socket
import time
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from auvlink.mavlink.frame_codec import FrameCodec
from auvlink.mavlink.nav_sensors import AIDING_MESSAGES

WAIT_SLICE = 0.005
"""Default longest wait of ``wait_recv``, so callers still look at their clocks."""
HOT_CODECS = {
    codec.msgid: codec
    for codec in (
        FrameCodec(mavlink.MAVLink_odometry_message),
        FrameCodec(mavlink.MAVLink_hil_sensor_message),
        FrameCodec(mavlink.MAVLink_hil_actuator_controls_message),
        *(FrameCodec(cls) for cls in AIDING_MESSAGES),
    )
}
"""The simulator link's messages of every lockstep turn (the sample, ODOMETRY or HIL_SENSOR,
and its answer) and the navigation sensors' aiding messages, framed without pymavlink's
generic path (2-2.5x faster); every other message, and any signed link, goes through
pymavlink."""


class LinkError(ValueError):
    """A link URL or address that cannot be used; the message says why."""


@dataclass(frozen=True)
class LinkAddress:
    """Where a link goes: ``udpin`` listens on host:port, ``udpout`` sends to host:port."""

    mode: str
    host: str
    port: int

    def __str__(self) -> str:
        return f"{self.mode}:{self.host}:{self.port}"


def parse_host_port(text: str, default_host: str = "127.0.0.1") -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = default_host, text
    try:
        number = int(port)
    except ValueError:
        raise LinkError(f"'{text}' is not HOST:PORT (port must be a number)") from None
    if not 0 < number < 65536:
        raise LinkError(f"port {number} out of range 1-65535")
    return host or default_host, number


def parse_url(url: str) -> LinkAddress:
    """Parse ``udpin:HOST:PORT`` or ``udpout:HOST:PORT`` (the forms MAVProxy and mavutil use)."""
    mode, sep, rest = url.partition(":")
    if not sep or mode not in ("udpin", "udpout", "udp"):
        raise LinkError(f"'{url}' is not a udpin:HOST:PORT or udpout:HOST:PORT URL")
    host, port = parse_host_port(rest)
    return LinkAddress("udpin" if mode == "udp" else mode, host, port)


class MavEndpoint:
    """One UDP socket speaking MAVLink 2 as (system, component).

    ``udpin`` binds and answers whoever spoke last; ``udpout`` sends to a fixed peer from an
    ephemeral port. ``recv`` drains what has arrived, ``wait_recv`` waits for it first.
    Neither raises on bad input.
    """

    def __init__(
        self,
        address: LinkAddress,
        system: int,
        component: int,
        peer_system: int | None = None,
    ) -> None:
        self.address = address
        self.peer_system = peer_system
        """With ``udpin``: only a datagram from this system id may make its sender the peer,
        so a stray or hostile sender cannot take the link over."""
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        if address.mode == "udpin":
            try:
                self.sock.bind((address.host, address.port))
            except OSError as exc:
                self.sock.close()
                raise LinkError(f"cannot listen on {address.host}:{address.port}: {exc}") from None
            self.peer: tuple[str, int] | None = None
        else:
            self.sock.bind(("127.0.0.1" if address.host.startswith("127.") else "", 0))
            self.peer = (address.host, address.port)
        self.sock.setblocking(False)
        self.mav = mavlink.MAVLink(None, srcSystem=system, srcComponent=component)
        self.mav.robust_parsing = True
        self.bad_datagrams = 0
        self.partial_frames = 0
        """Frames cut off by the end of their datagram (dropped: the next datagram never
        completes them)."""
        self.received = 0
        self.sent = 0

    def send(self, msg: mavlink.MAVLink_message) -> None:
        if self.peer is None:
            return
        mav = self.mav
        # the message's id, not ``msg.id``: a field of that name (HIL_SENSOR's) shadows it
        codec = HOT_CODECS.get(msg.get_msgId()) if not mav.signing.sign_outgoing else None
        if codec is not None:
            frame = codec.pack(msg, mav)
        else:
            frame = msg.pack(mav)
            mav.seq = (mav.seq + 1) % 256  # as pymavlink's MAVLink.send: ground stations
            mav.total_packets_sent += 1  # count lost packets from the sequence
        try:
            self.sock.sendto(frame, self.peer)
            self.sent += 1
        except OSError:
            pass  # nobody listening yet (connection refused): the next send tries again

    def recv(self, limit: int = 64) -> list[mavlink.MAVLink_message]:
        """Drain up to ``limit`` datagrams without waiting; every valid message in them."""
        out: list[mavlink.MAVLink_message] = []
        for _ in range(limit):
            try:
                data, sender = self.sock.recvfrom(65535, socket.MSG_DONTWAIT)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue
            out.extend(self._accept(data, sender))
        return out

    def recv_datagram(self) -> list[mavlink.MAVLink_message] | None:
        """One datagram's valid messages without waiting (empty for one with none, junk
        included); None when no datagram waits."""
        while True:
            try:
                data, sender = self.sock.recvfrom(65535, socket.MSG_DONTWAIT)
            except (BlockingIOError, InterruptedError):
                return None
            except OSError:
                continue
            return self._accept(data, sender)

    def wait_recv(
        self, timeout: float = WAIT_SLICE, spin: float = 0.0
    ) -> list[mavlink.MAVLink_message]:
        """Wait up to ``timeout`` for datagrams; their valid messages (none on timeout).

        With ``spin`` the first part of the wait polls the socket instead of sleeping,
        yielding the core between polls to anything else runnable. Lockstep uses it: on this
        VM waking a sleeping receiver costs ~35 us per datagram, ten times the whole raw
        exchange (the two floors of tools/bench_lockstep.py). After the spin, select, then a
        non-blocking read (a receiver asleep in select wakes faster than one in recvfrom).
        """
        if spin > 0.0:
            end = time.perf_counter() + min(spin, timeout)
            while True:
                msgs = self.recv(limit=1)  # the turn's one datagram; any more come next call
                if msgs or time.perf_counter() >= end:
                    break
                os.sched_yield()
            if msgs:
                return msgs
            timeout = max(0.0, timeout - spin)
        ready, _, _ = select.select([self.sock], [], [], timeout)
        return self.recv() if ready else []

    def _accept(self, data: bytes, sender) -> list[mavlink.MAVLink_message]:
        msgs = self._parse(data)
        if msgs is None:
            self.bad_datagrams += 1
            return []
        if self.address.mode == "udpin" and (
            self.peer_system is None or any(m.get_srcSystem() == self.peer_system for m in msgs)
        ):
            self.peer = sender
        self.received += len(msgs)
        return msgs

    def _parse(self, data: bytes) -> list | None:
        """The datagram's checked messages, None if it has none. A datagram is a whole unit
        on UDP: it is parsed on its own and nothing of it is carried into the next one."""
        mav = self.mav
        if _single_v2_frame(data):
            codec = HOT_CODECS.get(data[7] | data[8] << 8 | data[9] << 16)
            if codec is not None and data[2] == 0 and mav.signing.secret_key is None:
                msg = codec.unpack(data)
                return None if msg is None else [msg]
            try:
                msg = mav.decode(bytearray(data))  # checks length, CRC and signature
            except Exception:
                return None
            return [msg] if _checked(msg) else None
        try:
            msgs = mav.parse_buffer(data) or []
        except Exception:  # pymavlink raises a variety of errors on garbage
            msgs = []
        if mav.buf_len():
            self.partial_frames += 1
        mav.buf, mav.buf_index = bytearray(), 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2
        mav.have_prefix_error = False
        return [m for m in msgs if _checked(m)] or None

    def close(self) -> None:
        self.sock.close()


def _checked(msg: mavlink.MAVLink_message) -> bool:
    """True for a message whose CRC was checked: not pymavlink's BAD_DATA, nor its UNKNOWN_*
    for an id outside the dialect (no CRC extra to check it with). Only these may choose
    the peer or reach the handlers."""
    return not isinstance(msg, mavlink.MAVLink_bad_data | mavlink.MAVLink_unknown)


def _single_v2_frame(data: bytes) -> bool:
    """True when the datagram is exactly one unsigned or signed MAVLink 2 frame."""
    if len(data) < 12 or data[0] != 0xFD or data[2] & ~0x01:
        return False
    signature = 13 if data[2] & 0x01 else 0
    return len(data) == 12 + data[1] + signature
