"""The readings as messages: each becomes its message(s), and the bytes decode back to it."""

import pytest
from pymavlink.dialects.v20 import ardupilotmega as apm

from auvlink.geo import GeoOrigin
from auvlink.mavlink import nav_sensors as codec
from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame, UsblFix
from sitl.nav_sensors.messages import NavMessages
from sitl.nav_sensors.readings import DvlPing, GpsReading, PressureReading, UsblReading

ORIGIN = GeoOrigin(36.7, -122.1)


def _wire(messages):
    sender, receiver = apm.MAVLink(None, srcSystem=1, srcComponent=25), apm.MAVLink(None)
    return [receiver.decode(bytearray(m.pack(sender))) for m in messages]


def test_each_reading_becomes_its_messages_and_reads_back():
    of = NavMessages(ORIGIN).of
    (imu,) = _wire(of(ImuFrame(1.5, (0.1, 0.0, -9.8), (0.0, 0.0, 0.2), None)))
    assert imu.get_type() == "HIL_SENSOR" and codec.decode_imu(imu).mag is None
    (depth,) = _wire(of(PressureReading(1.5, 2000.0, 15.0)))
    assert codec.decode_pressure(depth) == pytest.approx((1.5, 2000.0, 15.0))
    ping = DvlPing(DvlReading(2.0, 0.5, -0.1, 0.05), 0.2, 0.02, 12.3, 0.05, 50.0)
    altitude, velocity = _wire(of(ping))  # the driver's order
    assert codec.decode_altitude(altitude) == pytest.approx((2.0, 12.3))
    got = codec.decode_dvl(velocity)
    assert (got.t, got.valid) == (2.0, True)
    assert (got.u, got.v, got.w) == pytest.approx((0.5, -0.1, 0.05), rel=1e-6)
    (gps,) = _wire(of(GpsReading(GpsFix(3.0, 10.0, -20.0), 2.0, 10)))
    fix = codec.decode_position(gps, ORIGIN)
    assert gps.gps_id == 0 and (fix.x, fix.y) == pytest.approx((10.0, -20.0), abs=0.02)
    (usbl,) = _wire(of(UsblReading(UsblFix(4.0, 30.0, 40.0, 120.0, 130.0), 1.8)))
    acoustic = codec.decode_position(usbl, ORIGIN)
    assert usbl.gps_id == 1 and usbl.horiz_accuracy == pytest.approx(1.8)
    assert (acoustic.t, acoustic.z) == pytest.approx((4.0, 120.0))
