"""NAMED_VALUE_FLOAT "PilotGain": the joystick gain, as ArduSub reports it (JS_GAIN_DEFAULT);
QGroundControl's ArduSub plugin shows it beside the joystick indicator."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "NAMED_VALUE_FLOAT"
STREAM = Stream(MESSAGE, 1.0, 1.0)


def build(v: Onboard) -> mavlink.MAVLink_named_value_float_message:
    return mavlink.MAVLink_named_value_float_message(
        v.time_boot_ms, b"PilotGain", v.commander.pilot.gain
    )
