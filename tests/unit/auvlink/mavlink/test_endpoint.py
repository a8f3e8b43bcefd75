"""The endpoint's datagram parser under arbitrary bytes: it never raises, never hands on a
half-parsed message, and counts every datagram it drops."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint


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
        assert all(m.get_type() not in ("BAD_DATA", "UNKNOWN") for m in msgs)
        assert msgs or endpoint.bad_datagrams == 1
    finally:
        endpoint.close()
