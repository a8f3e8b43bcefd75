"""The navigation sensors on the simulator link, as the drivers real vehicles run send them.

Every stamp is simulation time (us, or ms where the message has only that); lat/lon convert
through the local frame's geodetic origin, the same on both ends (``--origin``).

- IMU and compass: HIL_SENSOR, the message MAVLink defines for simulated sensors reaching an
  autopilot (ArduSub's own IMU and compass sit on its board, with no message of their own).
  Specific force (m/s^2, body FRD; at rest z = -g), rates (rad/s), field (gauss);
  ``fields_updated`` bits 0-5 always, 6-8 only when the compass measured at this sample;
  pressure, temperature and their bits unused (the depth sensor has its own message).
- Depth: SCALED_PRESSURE2, ArduSub's external pressure sensor (press_abs hPa, cdegC).
- DVL: VISION_POSITION_DELTA as the BlueOS Water Linked DVL driver sends it: position_delta
  the body-frame velocity times the ping interval (time_delta_usec), angle_delta zero,
  confidence 100 (1 - min(fom, 0.4) / 0.4) %; with its altitude above the bottom in
  DISTANCE_SENSOR (orientation PITCH_270, down). Without bottom lock neither is sent.
- GPS: GPS_INPUT gps_id 0, as a GPS on a companion computer feeds ArduPilot.
- USBL: GPS_INPUT gps_id 1, as Water Linked's Underwater GPS sends its acoustic fixes:
  time_usec is the instant measured, earlier than the arrival by the acoustic travel time;
  the transceiver is at the origin on the surface, so the slant range is the fix's distance
  from it.

Decoding never raises: a field out of its range becomes NaN, which the estimator refuses and
counts (autopilot/core/navigation/estimator.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as apm
from pymavlink.dialects.v20 import common as mavlink

from auvlink.geo import GeoOrigin
from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame, UsblFix

GPS_ID, USBL_ID = 0, 1
"""GPS_INPUT's gps_id of the surface GPS and of the acoustic positioner."""
IMU_FIELDS = 0b111111
"""HIL_SENSOR fields_updated of the accelerometer and gyro (bits 0-5)."""
MAG_FIELDS = 0b111000000
"""HIL_SENSOR fields_updated of the magnetometer (bits 6-8)."""
FIX_3D = mavlink.GPS_FIX_TYPE_3D_FIX
POSITION_ONLY = (
    mavlink.GPS_INPUT_IGNORE_FLAG_VEL_HORIZ
    | mavlink.GPS_INPUT_IGNORE_FLAG_VEL_VERT
    | mavlink.GPS_INPUT_IGNORE_FLAG_SPEED_ACCURACY
    | mavlink.GPS_INPUT_IGNORE_FLAG_VERTICAL_ACCURACY
)
"""GPS_INPUT's ignore_flags for a fix with a position and its horizontal accuracy only."""
FOM_MAX = 0.4
"""The DVL figure of merit (m/s) at and beyond which the driver reports 0 % confidence."""
DOWN = mavlink.MAV_SENSOR_ROTATION_PITCH_270
CM_PER_M = 100.0
COVARIANCE_UNKNOWN = 255
"""DISTANCE_SENSOR's covariance when the sensor does not give one."""
UINT16_MAX = 0xFFFF
AIDING_MESSAGES = (
    mavlink.MAVLink_scaled_pressure2_message,
    apm.MAVLink_vision_position_delta_message,
    mavlink.MAVLink_distance_sensor_message,
    mavlink.MAVLink_gps_input_message,
)
"""The aiding sensors' messages: with HIL_SENSOR, the simulator link's hot path framing
(auvlink/mavlink/endpoint.py), 20 to 40 a second besides the samples."""


def stamp_us(t: float) -> int:
    """Simulation time (s) as a message's microseconds."""
    return round(t * 1e6)


def encode_imu(frame: ImuFrame) -> mavlink.MAVLink_hil_sensor_message:
    """HIL_SENSOR of one IMU sample (and the compass's field when it measured)."""
    mag = frame.mag
    ax, ay, az = frame.accel
    gx, gy, gz = frame.gyro
    mx, my, mz = mag if mag is not None else (0.0, 0.0, 0.0)
    updated = IMU_FIELDS | (MAG_FIELDS if mag is not None else 0)
    return mavlink.MAVLink_hil_sensor_message(
        stamp_us(frame.t), ax, ay, az, gx, gy, gz, mx, my, mz, 0.0, 0.0, 0.0, 0.0, updated, 0
    )


def decode_imu(msg: mavlink.MAVLink_hil_sensor_message) -> ImuFrame:
    """The raw sample of a HIL_SENSOR; ``mag`` only when its bits say it is fresh."""
    fresh = msg.fields_updated & MAG_FIELDS == MAG_FIELDS
    return ImuFrame(
        msg.time_usec * 1e-6,
        (msg.xacc, msg.yacc, msg.zacc),
        (msg.xgyro, msg.ygyro, msg.zgyro),
        (msg.xmag, msg.ymag, msg.zmag) if fresh else None,
    )


def encode_pressure(t: float, pressure_hpa: float, temperature_c: float):
    """SCALED_PRESSURE2 of the external depth sensor at simulation time ``t``."""
    return mavlink.MAVLink_scaled_pressure2_message(
        round(t * 1000.0) & 0xFFFFFFFF,
        pressure_hpa,
        0.0,
        max(-32767, min(32767, round(temperature_c * 100.0))),
        0,
    )


def decode_pressure(msg: mavlink.MAVLink_scaled_pressure2_message) -> tuple[float, float, float]:
    """(simulation time s, pressure hPa, temperature degC) of a SCALED_PRESSURE2."""
    return msg.time_boot_ms * 1e-3, msg.press_abs, msg.temperature / 100.0


def dvl_confidence(fom: float) -> int:
    """The driver's confidence (%) from the DVL's figure of merit (its velocity SD, m/s); at
    least 1 below ``FOM_MAX``, since 0 says the ping has no lock."""
    if not fom < FOM_MAX:
        return 0
    return max(1, round(100.0 * (1.0 - max(0.0, fom) / FOM_MAX)))


def encode_dvl(reading: DvlReading, interval: float, fom: float):
    """VISION_POSITION_DELTA of one ping with bottom lock: velocity times ``interval`` (s,
    since the previous ping); ``fom`` the DVL's figure of merit (m/s)."""
    return apm.MAVLink_vision_position_delta_message(
        stamp_us(reading.t),
        stamp_us(interval),
        (0.0, 0.0, 0.0),
        (reading.u * interval, reading.v * interval, reading.w * interval),
        dvl_confidence(fom),
    )


def decode_dvl(msg) -> DvlReading:
    """The body velocity of a VISION_POSITION_DELTA: the delta over its interval. A zero
    interval gives NaN (refused); zero confidence is a reading without lock."""
    dt = msg.time_delta_usec * 1e-6
    du, dv, dw = msg.position_delta
    if dt <= 0.0:
        return DvlReading(msg.time_usec * 1e-6, math.nan, math.nan, math.nan, False)
    return DvlReading(msg.time_usec * 1e-6, du / dt, dv / dt, dw / dt, msg.confidence > 0)


def encode_altitude(t: float, altitude: float, min_m: float, max_m: float):
    """DISTANCE_SENSOR of the DVL's altitude above the bottom (m), looking down."""
    return mavlink.MAVLink_distance_sensor_message(
        round(t * 1000.0) & 0xFFFFFFFF,
        _centimetres(min_m),
        _centimetres(max_m),
        _centimetres(altitude),
        mavlink.MAV_DISTANCE_SENSOR_ULTRASOUND,
        0,
        DOWN,
        COVARIANCE_UNKNOWN,
    )


def decode_altitude(msg: mavlink.MAVLink_distance_sensor_message) -> tuple[float, float]:
    """(simulation time s, altitude above the bottom m) of a downward DISTANCE_SENSOR;
    NaN altitude for any other orientation."""
    if msg.orientation != DOWN:
        return msg.time_boot_ms * 1e-3, math.nan
    return msg.time_boot_ms * 1e-3, msg.current_distance / CM_PER_M


def encode_gps(fix: GpsFix, origin: GeoOrigin, accuracy: float, satellites: int = 10):
    """GPS_INPUT (gps_id 0) of a surface GPS fix; ``accuracy`` its horizontal SD (m)."""
    return _gps_input(fix.t, GPS_ID, origin.to_geodetic(fix.x, fix.y, 0.0), accuracy, satellites)


def encode_usbl(fix: UsblFix, origin: GeoOrigin, accuracy: float):
    """GPS_INPUT (gps_id 1) of an acoustic fix, stamped with the instant it measured."""
    return _gps_input(fix.t, USBL_ID, origin.to_geodetic(fix.x, fix.y, fix.z), accuracy, 0)


def _gps_input(t: float, gps_id: int, point, accuracy: float, satellites: int):
    return mavlink.MAVLink_gps_input_message(
        stamp_us(t), gps_id, POSITION_ONLY, 0, 0, FIX_3D,
        round(point.lat * 1e7), round(point.lon * 1e7), point.alt,
        1.0, 1.0, 0.0, 0.0, 0.0, 0.0, accuracy, 0.0, satellites, 0,
    )  # fmt: skip


@dataclass(slots=True)
class GpsReport:
    """What a GPS receiver says of its fix besides the position, as AP_GPS keeps it for
    GPS_RAW_INT: satellites in view, the dilutions of precision and the horizontal accuracy
    (m; NaN when the receiver gave none)."""

    t: float
    satellites: int
    hdop: float
    vdop: float
    horiz_accuracy: float


def decode_gps_report(msg: mavlink.MAVLink_gps_input_message) -> GpsReport | None:
    """The receiver's report of a GPS_INPUT of the surface GPS (gps_id 0) with a 3D fix;
    None otherwise (the acoustic positioner's fixes are not a GPS's, as in ArduPilot, where
    a second GPS_INPUT id is a second receiver)."""
    if msg.fix_type < FIX_3D or msg.gps_id != GPS_ID:
        return None
    ignored = msg.ignore_flags & mavlink.GPS_INPUT_IGNORE_FLAG_HORIZONTAL_ACCURACY
    accuracy = math.nan if ignored else float(msg.horiz_accuracy)
    return GpsReport(msg.time_usec * 1e-6, msg.satellites_visible, msg.hdop, msg.vdop, accuracy)


def decode_position(msg: mavlink.MAVLink_gps_input_message, origin: GeoOrigin):
    """The fix of a GPS_INPUT: a GpsFix (gps_id 0), a UsblFix (gps_id 1), or None for no
    3D fix or another gps_id. Latitude or longitude out of range gives NaN (refused)."""
    if msg.fix_type < FIX_3D or msg.gps_id not in (GPS_ID, USBL_ID):
        return None
    lat, lon = msg.lat * 1e-7, msg.lon * 1e-7
    t = msg.time_usec * 1e-6
    if abs(lat) > 90.0 or abs(lon) > 180.0:
        x = y = math.nan
    else:
        x, y, _ = origin.to_local(lat, lon)
    if msg.gps_id == GPS_ID:
        return GpsFix(t, x, y)
    z = -msg.alt
    return UsblFix(t, x, y, z, math.sqrt(x * x + y * y + z * z))


def _centimetres(metres: float) -> int:
    if not math.isfinite(metres):
        return UINT16_MAX
    return max(0, min(UINT16_MAX - 1, round(metres * CM_PER_M)))
