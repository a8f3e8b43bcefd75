"""ArduSub's motor numbering: which output drives which thruster, and in which direction.

ArduSub mixes into numbered motors whose factors ``AP_Motors6DOF::setup_motors`` fixes per
frame (roll, pitch, yaw, throttle, forward, lateral); SERVO_OUTPUT_RAW's servoN_raw is motor N.
QGroundControl's motor page, pymavlink scripts and log tools read the outputs in that order,
so the vehicle reports its thrusters the same way. The vehicle file gives each thruster its
motor number; ``motor_direction`` checks the thruster's geometry against the motor's factors
and says whether a positive thrust of ours is a PWM above 1500 (1) or below (-1).

Sign conventions, read from the factors: a positive output of a horizontal motor pushes along
(forward, lateral) and turns the vehicle by the sign of its yaw factor; a vertical motor's
throttle factor is -1 because ArduSub's throttle is positive up, so its positive output pushes
down (body z), and then its roll factor is the sign of its y and its pitch factor that of -x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

PWM_NEUTRAL = 1500
PWM_RANGE = 400
"""ArduSub's MOT_PWM_MIN/MAX defaults, 1100 and 1900 us: 1500 +- 400 at full thrust."""
PARALLEL = 0.9
"""Least cosine between a thruster's direction and its motor's (forward, lateral): within 25
degrees, so a thruster cannot be given the motor of its neighbour (90 degrees off)."""


@dataclass(frozen=True)
class MotorFactors:
    """One motor's row of ``setup_motors``."""

    roll: float
    pitch: float
    yaw: float
    throttle: float
    forward: float
    lateral: float


FRAMES: dict[str, dict[int, MotorFactors]] = {
    # SUB_FRAME_VECTORED_6DOF (FRAME_CONFIG 2), the BlueROV2 Heavy: four vectored horizontal
    # thrusters (1 front right, 2 front left, 3 rear right, 4 rear left) and four vertical
    # ones (5 front right, 6 front left, 7 rear right, 8 rear left).
    "vectored-6dof": {
        1: MotorFactors(0, 0, 1, 0, -1, 1),
        2: MotorFactors(0, 0, -1, 0, -1, -1),
        3: MotorFactors(0, 0, -1, 0, 1, 1),
        4: MotorFactors(0, 0, 1, 0, 1, -1),
        5: MotorFactors(1, -1, 0, -1, 0, 0),
        6: MotorFactors(-1, -1, 0, -1, 0, 0),
        7: MotorFactors(1, 1, 0, -1, 0, 0),
        8: MotorFactors(-1, 1, 0, -1, 0, 0),
    },
}

FRAME_CONFIG = {"vectored-6dof": 2}
"""ArduSub's FRAME_CONFIG value of each frame (ArduSub/Parameters.cpp: 0 BlueROV1, 1 Vectored,
2 Vectored_6DOF, 3 Vectored_6DOF_90, 4-6 SimpleROV-3/4/5, 7 Custom)."""
FRAME_CONFIG_CUSTOM = 7
"""FRAME_CONFIG of thrusters that follow none of ArduSub's frames."""


def motor_direction(
    frame: str, motor: int, x: float, y: float, angle: float, vertical: bool
) -> int:
    """+1 if a positive thrust of the thruster at (x, y) (pushing along ``angle`` from the bow,
    or down when ``vertical``) is a positive output of ``motor`` of ``frame``, -1 if it is a
    negative one; ValueError saying why when the motor is not that thruster."""
    factors = FRAMES[frame].get(motor)
    if factors is None:
        raise ValueError(f"{frame} has motors {', '.join(map(str, FRAMES[frame]))}, not {motor}")
    if vertical:
        if factors.throttle == 0:
            raise ValueError(f"motor {motor} of {frame} is horizontal, the thruster vertical")
        # a positive output pushes down (throttle factor -1, throttle positive up)
        sign = -int(math.copysign(1, factors.throttle))
        checks = ((factors.roll, y, "roll", "y"), (factors.pitch, -x, "pitch", "-x"))
    else:
        if factors.throttle != 0:
            raise ValueError(f"motor {motor} of {frame} is vertical, the thruster horizontal")
        cx, cy = math.cos(angle), math.sin(angle)
        along = (cx * factors.forward + cy * factors.lateral) / math.hypot(
            factors.forward, factors.lateral
        )
        if abs(along) < PARALLEL:
            raise ValueError(
                f"motor {motor} of {frame} pushes along forward {factors.forward:g}, lateral "
                f"{factors.lateral:g}; the thruster at {math.degrees(angle):g} deg does not"
            )
        sign = 1 if along > 0 else -1
        checks = ((factors.yaw, x * cy - y * cx, "yaw", "yaw moment"),)
    for factor, ours, axis, what in checks:
        if factor and ours and (factor > 0) != (sign * ours > 0):
            raise ValueError(
                f"motor {motor} of {frame} has {axis} factor {factor:g}; the thruster's "
                f"{what} is {ours:+.2f} for that output: it sits elsewhere on the frame"
            )
    return sign


def pwm(command: float, direction: int) -> int:
    """The output of a normalised thrust command (-1..1) in us, 1100..1900, 1500 neutral."""
    c = max(-1.0, min(1.0, command * direction))
    return round(PWM_NEUTRAL + PWM_RANGE * c)
