"""The endpoint's datagram parser under arbitrary bytes: it never raises, never hands on a
half-parsed message or one whose CRC it could not check, counts every datagram it drops, and
never lets one datagram's bytes reach the next; only a checked frame chooses the peer."""

from __future__ import annotations

import select
import socket

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint, parse_url
from tests.support.vehicle_end import free_udp_port


def _valid_frame(draw_bytes: bytes) -> bytes:
    sender = mavlink.MAVLink(None, srcSystem=draw_bytes[0] if draw_bytes else 1, srcComponent=1)
    return sender.heartbeat_encode(12, 0, 0, 0, 0).pack(sender)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300), st.integers(0, 299), st.integers(0, 255))
def test_the_link_parser_never_raises_and_counts_what_it_drops(data, cut, flip):
    endpoint = MavEndpoint(LinkAddress("udpout", "127.0.0.1", 9), 1, 1)
    try:
        frame = bytearray(_valid_frame(data))
        mutated = bytes(frame[: cut % (len(frame) + 1)]) + data
        if mutated and flip:
            m = bytearray(mutated)
            m[flip % len(m)] ^= flip
            mutated = bytes(m)
        msgs = endpoint._accept(mutated, ("127.0.0.1", 1))
        assert not any(
            m.get_type() == "BAD_DATA" or m.get_type().startswith("UNKNOWN") for m in msgs
        )
        assert msgs or endpoint.bad_datagrams == 1
    finally:
        endpoint.close()


def _link() -> tuple[MavEndpoint, socket.socket, socket.socket]:
    """A udpin endpoint, its ground station's socket (the peer once it speaks) and a stranger's."""
    vehicle = MavEndpoint(parse_url(f"udpin:127.0.0.1:{free_udp_port()}"), 1, 1)
    gcs, stranger = (socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2))
    for s in (gcs, stranger):
        s.bind(("127.0.0.1", 0))
        s.settimeout(5.0)
    return vehicle, gcs, stranger


def _heartbeat(system: int = 255, v1: bool = False) -> bytes:
    sender = mavlink.MAVLink(None, srcSystem=system, srcComponent=190)
    return sender.heartbeat_encode(6, 8, 0, 0, 0).pack(sender, force_mavlink1=v1)


def _drain(endpoint: MavEndpoint, datagrams: int) -> list:
    """The messages of the next ``datagrams`` datagrams, read one at a time (5 s for each)."""
    got: list = []
    for _ in range(datagrams):
        assert select.select([endpoint.sock], [], [], 5.0)[0], "a datagram never arrived"
        got += endpoint.recv(limit=1)
    return got


UNKNOWN_ID_FRAME = bytes.fromhex("fd0000000001014c4c4c0000")
"""A MAVLink 2 frame of an id no dialect has (0x4c4c4c): its CRC cannot be checked."""


@pytest.mark.parametrize(
    "junk",
    [UNKNOWN_ID_FRAME, UNKNOWN_ID_FRAME + UNKNOWN_ID_FRAME, b"\x01\x02" + UNKNOWN_ID_FRAME],
    ids=["one frame", "two frames", "behind garbage"],
)
def test_a_datagram_without_a_checked_crc_does_not_take_the_link_over(junk):
    vehicle, gcs, stranger = _link()
    try:
        gcs.sendto(_heartbeat(), vehicle.sock.getsockname())
        assert [m.get_type() for m in _drain(vehicle, 1)] == ["HEARTBEAT"]
        stranger.sendto(junk, vehicle.sock.getsockname())
        assert _drain(vehicle, 1) == []
        assert vehicle.bad_datagrams == 1
        vehicle.send(mavlink.MAVLink_heartbeat_message(12, 3, 0, 19, 4, 3))
        assert gcs.recvfrom(512)[0][0] == 0xFD  # the ground station still hears the vehicle
    finally:
        for s in (vehicle, gcs, stranger):
            s.close()


def test_a_partial_frame_ends_with_its_datagram():
    vehicle, gcs, _stranger = _link()
    try:
        two = _heartbeat(254) + _heartbeat(255)
        for datagram in (b"\xfd\xff", _heartbeat(v1=True), b"\xfd\xff", two):
            gcs.sendto(datagram, vehicle.sock.getsockname())
        got = _drain(vehicle, 4)
        assert [(m.get_type(), m.get_srcSystem()) for m in got] == [
            ("HEARTBEAT", 255),
            ("HEARTBEAT", 254),
            ("HEARTBEAT", 255),
        ]
        assert vehicle.partial_frames == 2 and vehicle.bad_datagrams == 2
    finally:
        vehicle.close()
        gcs.close()
        _stranger.close()


def test_one_datagram_at_a_time_junk_is_an_empty_one_and_none_is_nothing_left():
    vehicle, gcs, stranger = _link()
    try:
        for data in (b"garbage" * 3, _heartbeat()):
            gcs.sendto(data, vehicle.sock.getsockname())
        assert select.select([vehicle.sock], [], [], 5.0)[0]
        got = []
        for _ in range(200):  # both are on their way on loopback
            msgs = vehicle.recv_datagram()
            if msgs is not None:
                got.append([m.get_type() for m in msgs])
            if len(got) == 2:
                break
            select.select([vehicle.sock], [], [], 0.05)
        assert got == [[], ["HEARTBEAT"]]
        assert vehicle.recv_datagram() is None and vehicle.bad_datagrams == 1
    finally:
        for s in (vehicle.sock, gcs, stranger):
            s.close()
