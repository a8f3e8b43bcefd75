"""SERVO_OUTPUT_RAW: each thruster's PWM in ArduSub's motor order (servoN_raw is motor N).

From the normalised commands (-1..1) last sent to the simulator: 1500 us neutral, 1100 and
1900 at full (ArduSub's MOT_PWM_MIN and MAX defaults), mirrored for a thruster that pushes the
other way round from its motor's factors (``Thruster.motor_direction``). Disarmed, every
thruster sits at 1500, as ArduSub's outputs do; an output no thruster drives is 0. A vehicle
file without motor numbers reports its thrusters in its own order. time_usec is simulation
time, wrapping as the uint32 field does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream
from auvlink.mavlink.motor_frames import pwm

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "SERVO_OUTPUT_RAW"
STREAM = Stream(MESSAGE, 2.0)
OUTPUTS = 16


def outputs(v: Onboard) -> list[int]:
    """The 16 outputs' PWM, us."""
    servos = [0] * OUTPUTS
    commands = v.thruster_commands
    for i, t in enumerate(v.vehicle.thrusters):
        number = t.motor if t.motor is not None else i + 1
        if number <= OUTPUTS:
            servos[number - 1] = pwm(commands[i] if i < len(commands) else 0.0, t.motor_direction)
    return servos


def build(v: Onboard) -> mavlink.MAVLink_servo_output_raw_message:
    return mavlink.MAVLink_servo_output_raw_message(int(v.sim_t * 1e6) & 0xFFFFFFFF, 0, *outputs(v))
