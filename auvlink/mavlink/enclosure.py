"""The electronics enclosure's sensors on the simulator link, as ArduSub's hardware reports them.

- The internal barometer (ArduSub's barometer 0, on the flight controller inside the enclosure,
  which failsafe_internal_pressure_check and failsafe_internal_temperature_check read) sends
  SCALED_PRESSURE: press_abs in hPa, temperature in cdegC; press_diff and
  temperature_press_diff 0 (not measured).
- The leak detector sends SYS_STATUS as a MAVLink subsystem in its own enclosure does for
  ArduSub (GCS_MAVLINK_Sub handles it): MAV_SYS_STATUS_EXTENSION_USED in present, the
  extended bit MAV_SYS_STATUS_SENSOR_LEAK present and enabled, healthy while dry.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

LEAK = mavlink.MAV_SYS_STATUS_SENSOR_LEAK
EXTENDED = mavlink.MAV_SYS_STATUS_EXTENSION_USED
PA_PER_HPA = 100.0


def encode_baro(t: float, pressure_pa: float, temperature_c: float):
    """SCALED_PRESSURE of the internal barometer at simulation time ``t``."""
    return mavlink.MAVLink_scaled_pressure_message(
        int(t * 1000) & 0xFFFFFFFF,
        pressure_pa / PA_PER_HPA,
        0.0,
        max(-32767, min(32767, round(temperature_c * 100.0))),
        0,
    )


def decode_baro(msg: mavlink.MAVLink_scaled_pressure_message) -> tuple[float, float]:
    """Pressure (Pa) and temperature (degC) of a SCALED_PRESSURE."""
    return msg.press_abs * PA_PER_HPA, msg.temperature / 100.0


def encode_leak(wet: bool):
    """SYS_STATUS of the leak detector: wet is enabled and not healthy."""
    return mavlink.MAVLink_sys_status_message(
        EXTENDED, EXTENDED, EXTENDED, 0, 0xFFFF, -1, -1, 0, 0, 0, 0, 0, 0,
        LEAK, LEAK, 0 if wet else LEAK,
    )  # fmt: skip


def decode_leak(msg: mavlink.MAVLink_sys_status_message) -> bool | None:
    """Wet (True) or dry of a leak detector's SYS_STATUS; None when it carries no detector."""
    if not msg.onboard_control_sensors_present & EXTENDED:
        return None
    if not msg.onboard_control_sensors_enabled_extended & LEAK:
        return None
    return not msg.onboard_control_sensors_health_extended & LEAK
