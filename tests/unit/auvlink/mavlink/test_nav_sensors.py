"""The navigation sensors' messages: each reading survives the wire (real MAVLink bytes, parsed
by the endpoint's dialect) to the resolution of its fields, and garbage decodes to what the
estimator refuses, never to an exception."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink.dialects.v20 import ardupilotmega as apm

from auvlink.geo import GeoOrigin
from auvlink.mavlink import nav_sensors as codec
from auvlink.mavlink.endpoint import HOT_CODECS
from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame, UsblFix

ORIGIN = GeoOrigin(36.7, -122.1)


def wire(msg):
    """The message as the other end decodes it: packed by a sender, parsed from the bytes."""
    sender = apm.MAVLink(None, srcSystem=1, srcComponent=25)
    receiver = apm.MAVLink(None)
    return receiver.decode(bytearray(msg.pack(sender)))


finite = st.floats(-50.0, 50.0, allow_nan=False)


@given(st.floats(0.0, 1e5), st.tuples(finite, finite, finite), st.tuples(finite, finite, finite),
       st.one_of(st.none(), st.tuples(finite, finite, finite)))  # fmt: skip
def test_an_imu_sample_and_its_compass_field_cross_the_wire(t, accel, gyro, mag):
    got = codec.decode_imu(wire(codec.encode_imu(ImuFrame(t, accel, gyro, mag))))
    assert got.t == pytest.approx(t, abs=1e-6)
    assert got.accel == pytest.approx(accel, rel=1e-6, abs=1e-6)  # float32 on the wire
    assert got.gyro == pytest.approx(gyro, rel=1e-6, abs=1e-6)
    assert (got.mag is None) == (mag is None)
    if mag is not None:
        assert got.mag == pytest.approx(mag, rel=1e-6, abs=1e-6)


def test_a_stale_compass_field_is_not_handed_on_as_a_measurement():
    msg = codec.encode_imu(ImuFrame(1.0, (0, 0, -9.8), (0, 0, 0.1), (0.2, -0.1, 0.4)))
    msg.fields_updated &= ~codec.MAG_FIELDS | 0b01000000  # one axis fresh is not a field
    assert codec.decode_imu(wire(msg)).mag is None


@given(st.floats(0.0, 1e4), st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3),
       st.floats(0.05, 1.0), st.floats(0.0, 1.0))  # fmt: skip
def test_a_dvl_ping_is_its_velocity_times_its_interval(t, u, v, w, interval, fom):
    msg = wire(codec.encode_dvl(DvlReading(t, u, v, w), interval, fom))
    assert msg.get_type() == "VISION_POSITION_DELTA" and list(msg.angle_delta) == [0, 0, 0]
    scaled = 100 * (1 - min(fom, 0.4) / 0.4)
    assert msg.confidence == (pytest.approx(scaled, abs=0.5) if scaled >= 1 or fom >= 0.4 else 1)
    got = codec.decode_dvl(msg)
    assert got.t == pytest.approx(t, abs=1e-6)
    # the delta is float32 and the interval whole microseconds
    assert (got.u, got.v, got.w) == pytest.approx((u, v, w), rel=1e-4, abs=1e-5)
    assert got.valid == (fom < 0.4)


def test_a_barely_good_ping_still_has_lock_and_a_bad_one_has_none():
    assert codec.dvl_confidence(0.399) == 1 and codec.dvl_confidence(0.4) == 0
    assert codec.dvl_confidence(math.nan) == 0 and codec.dvl_confidence(0.0) == 100


def test_a_dvl_ping_with_no_interval_is_refused_not_divided_by_zero():
    msg = codec.encode_dvl(DvlReading(2.0, 0.5, 0.0, 0.0), 0.2, 0.01)
    msg.time_delta_usec = 0
    got = codec.decode_dvl(wire(msg))
    assert math.isnan(got.u) and not got.valid


def test_the_dvl_altitude_is_a_downward_rangefinder_in_centimetres():
    msg = wire(codec.encode_altitude(3.5, 12.34, 0.05, 50.0))
    assert (msg.orientation, msg.min_distance, msg.max_distance) == (25, 5, 5000)
    assert codec.decode_altitude(msg) == pytest.approx((3.5, 12.34))
    msg.orientation = 0  # forward-looking: not an altitude
    assert math.isnan(codec.decode_altitude(msg)[1])


def test_the_depth_sensor_pressure_crosses_the_wire():
    t, hpa, temp = codec.decode_pressure(wire(codec.encode_pressure(12.345, 4040.25, 11.5)))
    assert (t, temp) == pytest.approx((12.345, 11.5)) and hpa == pytest.approx(4040.25, rel=1e-6)


@given(st.floats(-5000, 5000), st.floats(-5000, 5000), st.floats(0.0, 1e4))
def test_a_gps_fix_comes_back_in_the_local_frame_within_a_centimetre(x, y, t):
    msg = wire(codec.encode_gps(GpsFix(t, x, y), ORIGIN, accuracy=2.0))
    assert (msg.gps_id, msg.fix_type, msg.horiz_accuracy) == (0, 3, 2.0)
    got = codec.decode_position(msg, ORIGIN)
    assert isinstance(got, GpsFix)
    assert (got.x, got.y) == pytest.approx((x, y), abs=0.01)  # degE7 is 1.1 cm of latitude


def test_an_acoustic_fix_keeps_its_measurement_time_and_its_slant_range_from_the_origin():
    fix = UsblFix(100.25, 30.0, -40.0, 120.0, 130.0)
    got = codec.decode_position(wire(codec.encode_usbl(fix, ORIGIN, accuracy=1.3)), ORIGIN)
    assert isinstance(got, UsblFix)
    assert (got.t, got.x, got.y, got.z) == pytest.approx((100.25, 30.0, -40.0, 120.0), abs=0.01)
    assert got.slant_range == pytest.approx(130.0, abs=0.01)


def test_a_position_without_a_3d_fix_or_from_another_receiver_is_no_fix():
    msg = codec.encode_gps(GpsFix(1.0, 0.0, 0.0), ORIGIN, accuracy=2.0)
    msg.fix_type = 1
    assert codec.decode_position(wire(msg), ORIGIN) is None
    msg = codec.encode_gps(GpsFix(1.0, 0.0, 0.0), ORIGIN, accuracy=2.0)
    msg.gps_id = 7
    assert codec.decode_position(wire(msg), ORIGIN) is None


def test_a_latitude_beyond_the_pole_decodes_to_a_refusable_fix():
    msg = codec.encode_gps(GpsFix(1.0, 0.0, 0.0), ORIGIN, accuracy=2.0)
    msg.lat = 950_000_000
    got = codec.decode_position(wire(msg), ORIGIN)
    assert math.isnan(got.x) and math.isnan(got.y)


@given(st.floats(0.0, 1e5), finite, finite, finite, st.floats(0.01, 1.0), st.integers(0, 255))
def test_the_hot_path_frames_of_every_sensor_message_are_pymavlinks(t, a, b, c, interval, seq):
    """The endpoint frames the samples and the aiding messages itself (HOT_CODECS): byte for
    byte pymavlink's frames, read back to pymavlink's fields."""
    messages = [
        codec.encode_imu(ImuFrame(t, (a, b, c), (c, b, a), (b, a, c))),
        codec.encode_pressure(t, 1013.25 + abs(a), b),
        codec.encode_dvl(DvlReading(t, a, b, c), interval, 0.01),
        codec.encode_altitude(t, abs(a), 0.05, 50.0),
        codec.encode_gps(GpsFix(t, a, b), ORIGIN, 2.0),
        codec.encode_usbl(UsblFix(t, a, b, abs(c), math.sqrt(a * a + b * b + c * c)), ORIGIN, 0.5),
    ]
    for msg in messages:
        hot = HOT_CODECS[msg.get_msgId()]
        ours, theirs = apm.MAVLink(None, 1, 25), apm.MAVLink(None, 1, 25)
        ours.seq = theirs.seq = seq
        frame = hot.pack(msg, ours)
        assert frame == msg.pack(theirs), msg.get_type()
        assert repr(hot.unpack(frame).to_dict()) == repr(wire(msg).to_dict())
