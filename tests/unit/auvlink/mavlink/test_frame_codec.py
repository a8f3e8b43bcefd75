"""The hot-path framing: byte for byte what pymavlink writes and reads, and never less strict."""

from __future__ import annotations

import math
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink.endpoint import MavEndpoint, parse_url
from auvlink.mavlink.frame_codec import FrameCodec
from auvlink.mavlink.signing import setup_signing
from tests.support.vehicle_end import free_udp_port

ODOMETRY = FrameCodec(mavlink.MAVLink_odometry_message)
HIL = FrameCodec(mavlink.MAVLink_hil_actuator_controls_message)
SENSOR = FrameCodec(mavlink.MAVLink_hil_sensor_message)
KEY = bytes(range(32))

floats = st.floats(width=32, allow_nan=True, allow_infinity=True)


def _odometry(t, xyz, q, covariance) -> mavlink.MAVLink_odometry_message:
    nan6 = [math.nan] * 6
    return mavlink.MAVLink_odometry_message(
        t, 1, 12, *xyz, q, *nan6, covariance, covariance, 0, 1, 100
    )


def _same(a: mavlink.MAVLink_message, b: mavlink.MAVLink_message) -> bool:
    """Equal field by field, NaN equal to NaN (repr of float32 values is exact)."""
    return repr(a.to_dict()) == repr(b.to_dict())


@settings(max_examples=200, deadline=None)
@given(
    t=st.integers(0, 2**64 - 1),
    xyz=st.tuples(floats, floats, floats),
    q=st.lists(floats, min_size=4, max_size=4),
    covariance=st.lists(floats, min_size=21, max_size=21),
    seq=st.integers(0, 255),
)
def test_odometry_frames_are_byte_identical_to_pymavlink(t, xyz, q, covariance, seq):
    msg = _odometry(t, xyz, q, covariance)
    ours, theirs = mavlink.MAVLink(None, 7, 201), mavlink.MAVLink(None, 7, 201)
    ours.seq = theirs.seq = seq
    frame = ODOMETRY.pack(msg, ours)
    assert frame == msg.pack(theirs)
    assert ours.seq == (seq + 1) % 256
    decoded, reference = ODOMETRY.unpack(frame), mavlink.MAVLink(None).decode(bytearray(frame))
    assert _same(decoded, reference)
    assert (decoded.get_srcSystem(), decoded.get_srcComponent(), decoded.get_seq()) == (7, 201, seq)


@settings(max_examples=200, deadline=None)
@given(
    controls=st.lists(floats, min_size=16, max_size=16),
    mode=st.integers(0, 255),
    flags=st.integers(0, 2**64 - 1),
)
def test_actuator_frames_match_pymavlink_also_when_the_payload_is_trimmed(controls, mode, flags):
    msg = mavlink.MAVLink_hil_actuator_controls_message(12345, controls, mode, flags)
    frame = HIL.pack(msg, mavlink.MAVLink(None, 3, 1))
    assert frame == msg.pack(mavlink.MAVLink(None, 3, 1))
    assert _same(HIL.unpack(frame), mavlink.MAVLink(None).decode(bytearray(frame)))


@pytest.mark.parametrize("codec", [ODOMETRY, HIL, SENSOR], ids=lambda c: c.msg_class.msgname)
def test_a_decoded_message_carries_what_pymavlink_gives_one(codec):
    """The compiled decoder builds the message without its constructor: it must still have
    every attribute pymavlink's decoding gives it (those a handler or mavutil may read)."""
    msg = {
        "ODOMETRY": _odometry(77, (1.0, 2.0, 3.0), [1.0, 0.0, 0.0, 0.5], [0.25] * 21),
        "HIL_ACTUATOR_CONTROLS": mavlink.MAVLink_hil_actuator_controls_message(
            77, [0.5] * 16, 129, 3
        ),
        "HIL_SENSOR": mavlink.MAVLink_hil_sensor_message(77, *([0.5] * 13), 7, 2),
    }[codec.msg_class.msgname]
    sender = mavlink.MAVLink(None, 4, 9)
    sender.seq = 200
    frame = codec.pack(msg, sender)
    ours, theirs = codec.unpack(frame), mavlink.MAVLink(None).decode(bytearray(frame))
    assert type(ours) is type(theirs)
    assert set(vars(ours)) == set(vars(theirs))
    assert vars(ours._header) == vars(theirs._header)
    assert (ours.get_type(), ours.get_msgId(), ours.get_seq()) == (
        theirs.get_type(),
        theirs.get_msgId(),
        200,
    )
    assert ours._fieldnames == theirs._fieldnames and _same(ours, theirs)


def test_zero_thrust_is_trimmed_on_the_wire_and_read_back_as_zeros():
    msg = mavlink.MAVLink_hil_actuator_controls_message(0, [0.0] * 16, 0, 0)
    frame = HIL.pack(msg, mavlink.MAVLink(None, 1, 1))
    assert len(frame) == 12 + 1  # MAVLink 2 keeps at least one payload byte
    back = HIL.unpack(frame)
    assert back.controls == [0.0] * 16 and back.mode == 0 and back.flags == 0


def test_a_frame_that_is_not_exactly_right_is_refused():
    msg = mavlink.MAVLink_hil_actuator_controls_message(99, [0.5] * 16, 129, 0)
    frame = HIL.pack(msg, mavlink.MAVLink(None, 1, 1))
    flipped_crc = frame[:-1] + bytes([frame[-1] ^ 0x01])
    flipped_payload = frame[:20] + bytes([frame[20] ^ 0x40]) + frame[21:]
    assert HIL.unpack(frame) is not None
    for bad in (flipped_crc, flipped_payload, frame[:-1], frame + b"\x00", b"", frame[:5]):
        assert HIL.unpack(bad) is None
    assert ODOMETRY.unpack(frame) is None  # another message's id


def test_text_fields_are_not_taken():
    with pytest.raises(ValueError, match="text fields"):
        FrameCodec(mavlink.MAVLink_statustext_message)


def _pair(sign: bool = False) -> tuple[MavEndpoint, MavEndpoint]:
    port = free_udp_port()
    listener = MavEndpoint(parse_url(f"udpin:127.0.0.1:{port}"), 9, 201)
    talker = MavEndpoint(parse_url(f"udpout:127.0.0.1:{port}"), 9, 1)
    if sign:
        setup_signing(talker.mav, KEY)
        setup_signing(listener.mav, KEY)
    return listener, talker


def _receive(endpoint: MavEndpoint, n: int, until=None) -> list:
    """Messages received until there are ``n`` (or ``until()`` holds), for at most 30 s."""
    got, deadline = [], time.monotonic() + 30.0
    while len(got) < n and not (until and until()) and time.monotonic() < deadline:
        got += endpoint.wait_recv(0.05)
    return got


@settings(max_examples=100, deadline=None)
@given(values=st.lists(floats, min_size=13, max_size=13), updated=st.integers(0, 2**32 - 1),
       sensor_id=st.integers(0, 255))  # fmt: skip
def test_hil_sensor_frames_are_byte_identical_to_pymavlink(values, updated, sensor_id):
    """HIL_SENSOR has a field named ``id`` (which sensor): the frame keeps the message's."""
    msg = mavlink.MAVLink_hil_sensor_message(123456, *values, updated, sensor_id)
    ours, theirs = mavlink.MAVLink(None, 1, 25), mavlink.MAVLink(None, 1, 25)
    frame = SENSOR.pack(msg, ours)
    assert frame == msg.pack(theirs)
    assert _same(SENSOR.unpack(frame), mavlink.MAVLink(None).decode(bytearray(frame)))


def test_the_endpoint_sends_a_hil_sensor_whose_id_field_is_not_its_message_id():
    listener, talker = _pair()
    try:
        msg = mavlink.MAVLink_hil_sensor_message(5, *([0.5] * 13), 0b111111, 0)
        talker.send(msg)
        (got,) = _receive(listener, 1)
        assert (got.get_type(), got.get_msgId(), got.id, got.xacc) == ("HIL_SENSOR", 107, 0, 0.5)
    finally:
        listener.close()
        talker.close()


def test_the_sequence_number_advances_on_every_message_the_endpoint_sends():
    listener, talker = _pair()
    try:
        controls = mavlink.MAVLink_hil_actuator_controls_message(1, [0.1] * 16, 129, 0)
        heartbeat = mavlink.MAVLink_heartbeat_message(12, 3, 0, 19, 4, 3)
        for msg in (controls, heartbeat, controls, heartbeat):
            talker.send(msg)
        got = _receive(listener, 4)
        assert [m.get_seq() for m in got] == [0, 1, 2, 3]
        assert [m.get_type() for m in got] == ["HIL_ACTUATOR_CONTROLS", "HEARTBEAT"] * 2
    finally:
        listener.close()
        talker.close()


def test_a_signed_link_keeps_checking_signatures_on_the_hot_messages():
    listener, talker = _pair(sign=True)
    stranger = MavEndpoint(parse_url(f"udpout:127.0.0.1:{listener.sock.getsockname()[1]}"), 9, 1)
    try:
        controls = mavlink.MAVLink_hil_actuator_controls_message(1, [0.1] * 16, 129, 0)
        talker.send(controls)
        got = _receive(listener, 1)
        assert [m.get_type() for m in got] == ["HIL_ACTUATOR_CONTROLS"] and got[0]._signed
        stranger.send(controls)  # unsigned: what the fast path would have taken
        assert _receive(listener, 1, until=lambda: listener.bad_datagrams) == []
        assert listener.bad_datagrams == 1
    finally:
        for e in (listener, talker, stranger):
            e.close()
