"""The pilot's sticks: the latest input, the joystick gain, and the speeds the sticks command.

ArduSub takes pilot input as RC channels: channel 3 throttle (heave, up above 1500), 4 yaw,
5 forward, 6 lateral, 1100-1900 us with 1500 neutral. MANUAL_CONTROL from a gamepad is turned
into the same channels, scaled by the joystick gain (x, y, r in -1000..1000 to 1500 +- 400
gain us; z in 0..1000, 500 neutral, to 1500 +- 400 gain us); RC_CHANNELS_OVERRIDE sets them
directly. Here a channel is kept normalised to -1..1 (1500 +- 400 us), so both paths meet in
``Sticks`` and the modes read one thing. Only the ground station whose system id is
``SYSID_MYGCS`` may send pilot input, as in ArduSub.

The gain buttons (``autopilot/core/buttons.py``) step the gain between JS_GAIN_MIN and
JS_GAIN_MAX in JS_GAIN_STEPS, as ArduSub's gain_inc / gain_dec, or toggle it between 50 % and
100 % (gain_toggle); input hold (input_hold_set) keeps the forward, lateral and throttle sticks
where they are when it is pressed, as ArduSub's joystick.cpp: the sticks then count only once
they have been back at neutral, and add to the held input.

The sticks hold their last value until new input comes; the pilot-input failsafe
(``failsafe.py``: ``FS_PILOT_INPUT``, ``FS_PILOT_TIMEOUT``) returns them to neutral when the
stream stops. A pilot lives in wall time: the stream's age is judged on the wall clock, and
what a stick commands (a force, a rate of depth or heading) acts in the vehicle's time, so at
``--speedup`` or in lockstep a stick held for a wall second moves the vehicle as far as that
many seconds of simulation take it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from autopilot.core.buttons import ButtonMap
from autopilot.core.parameters import ParamSpec, apply_defaults, declare

PWM_NEUTRAL = 1500
PWM_SPAN = 400
"""us from neutral to full stick: 1100-1900."""
MANUAL_CONTROL_FULL = 1000
AXIS_INVALID = 32767
"""MANUAL_CONTROL's INT16_MAX: the axis is not sent."""
HOLD_DEADBAND = 50
"""MANUAL_CONTROL units from neutral: a stick nearer is not held, and counts as back."""
GAIN_LOW, GAIN_HIGH = 0.5, 1.0
"""The two gains of ArduSub's gain_toggle."""


def per_hundred(centi: float) -> float:
    """cm/s (or cm/s/s), as ArduSub's pilot parameters are given, in m/s."""
    return centi / 100.0


PARAMETERS = (
    declare(
        "SYSID_MYGCS", 255, 1, 255, "", "system id of the ground station that may pilot",
        integer=True, field="my_gcs", convert=int,
    ),
    declare(
        "JS_GAIN_DEFAULT", 0.5, 0.1, 1.0, "",
        "joystick gain at start and when set: a full MANUAL_CONTROL stick is this share of a "
        "full RC channel",
        field="gain_default",
    ),
    declare(
        "JS_GAIN_MIN", 0.25, 0.1, 0.8, "", "lowest joystick gain of the gain buttons",
        field="gain_min",
    ),
    declare(
        "JS_GAIN_MAX", 1.0, 0.2, 1.0, "", "highest joystick gain of the gain buttons",
        field="gain_max",
    ),
    declare(
        "JS_GAIN_STEPS", 4, 1, 10, "",
        "gains from JS_GAIN_MIN to JS_GAIN_MAX the gain buttons step through; 1: always "
        "JS_GAIN_DEFAULT", integer=True, field="gain_steps", convert=int,
    ),
    declare(
        "PILOT_SPEED", 50.0, 10.0, 200.0, "cm/s", "horizontal speed of full stick, POSHOLD",
        field="speed", convert=per_hundred,
    ),
    declare(
        "PILOT_SPEED_UP", 50.0, 10.0, 500.0, "cm/s",
        "ascent speed of full throttle stick in the depth-holding modes",
        field="speed_up", convert=per_hundred,
    ),
    declare(
        "PILOT_SPEED_DN", 0.0, 0.0, 500.0, "cm/s",
        "descent speed of full throttle stick; 0 uses PILOT_SPEED_UP",
        field="speed_dn", convert=per_hundred,
    ),
    declare(
        "PILOT_ACCEL_Z", 50.0, 10.0, 500.0, "cm/s/s",
        "vertical acceleration of the pilot's depth target",
        field="accel_z", convert=per_hundred,
    ),
    declare(
        "PILOT_YAW_RATE", 15.0, 1.0, 90.0, "deg/s",
        "yaw rate of full yaw stick (in place of ArduSub's ACRO_YAW_P, made for faster craft)",
        field="yaw_rate", convert=math.radians,
    ),
)  # fmt: skip


@dataclass(slots=True)
class Sticks:
    """Normalised channels, -1..1: forward, lateral (right), throttle (up), yaw (clockwise)."""

    forward: float = 0.0
    lateral: float = 0.0
    throttle: float = 0.0
    yaw: float = 0.0

    @property
    def neutral(self) -> bool:
        return self.forward == self.lateral == self.throttle == self.yaw == 0.0


def _clamp(v: float) -> float:
    return max(-1.0, min(1.0, v))


class PilotInput:
    """The latest sticks and the parameters that scale them (fields set by ``PARAMETERS``)."""

    my_gcs: int
    gain: float
    """The joystick gain in use: JS_GAIN_DEFAULT as set, then as the gain buttons leave it."""
    gain_min: float
    gain_max: float
    gain_steps: int
    speed: float
    """m/s of full forward or lateral stick (POSHOLD)."""
    speed_up: float
    """m/s of full up stick."""
    speed_dn: float
    """m/s of full down stick as set: 0 takes ``speed_up`` (``speed_down``)."""
    accel_z: float
    """m/s/s of the pilot's depth target."""
    yaw_rate: float
    """rad/s of full yaw stick."""

    def __init__(self) -> None:
        self.sticks = Sticks()
        self.heard_at = -math.inf
        """Wall-clock time of the last input (the pilot failsafe's clock)."""
        self.buttons = ButtonMap()
        self._gain_default = 0.5
        self._low_gain = False
        """gain_toggle's state: the next toggle goes to the high gain."""
        self._last = (0, 0, MANUAL_CONTROL_FULL // 2)
        """The last MANUAL_CONTROL x, y, z (unsent axes at neutral): what input hold keeps."""
        self._held = (0, 0, 0)
        """The held x, y and z - 500 (ArduSub's xTrim, yTrim, zTrim)."""
        self._back_since_hold = True
        """The sticks were at neutral since input hold was set: they count again."""
        apply_defaults(self)

    @property
    def gain_default(self) -> float:
        return self._gain_default

    @gain_default.setter
    def gain_default(self, value: float) -> None:
        self._gain_default = value
        self.gain = value

    def step_gain(self, direction: int) -> None:
        """gain_inc (+1) or gain_dec (-1): one of JS_GAIN_STEPS from JS_GAIN_MIN to
        JS_GAIN_MAX; with one step, JS_GAIN_DEFAULT (kept within them)."""
        low = min(max(self.gain_min, 0.1), 0.8)
        high = min(max(self.gain_max, low), 1.0)
        if self.gain_steps <= 1:
            self.gain = min(max(self.gain_default, low), high)
            return
        step = (high - low) / (self.gain_steps - 1)
        self.gain = min(max(self.gain + direction * step, low), high)

    def toggle_gain(self) -> None:
        """gain_toggle: 50 %, then 100 %, then 50 % ..."""
        self._low_gain = not self._low_gain
        self.gain = GAIN_LOW if self._low_gain else GAIN_HIGH

    def hold_input(self) -> str:
        """input_hold_set: hold the forward, lateral and throttle sticks as they are (a stick
        within the deadband of neutral is not held); what to tell the pilot."""
        x, y, z = self._last
        was_held = any(self._held)
        self._held = tuple(  # type: ignore[assignment]
            v if abs(v) > HOLD_DEADBAND else 0 for v in (x, y, z - MANUAL_CONTROL_FULL // 2)
        )
        holding = any(self._held)
        self._back_since_hold = not holding
        if holding:
            return "#Input Hold Set"
        return "#Input Hold Disabled" if was_held else ""

    @property
    def input_held(self) -> bool:
        return any(self._held)

    @property
    def speed_down(self) -> float:
        """m/s of full down stick: PILOT_SPEED_DN, or PILOT_SPEED_UP while that is 0."""
        return self.speed_dn if self.speed_dn > 0.0 else self.speed_up

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def manual_control(self, x: int, y: int, z: int, r: int, now: float) -> None:
        """MANUAL_CONTROL: x forward, y right, r clockwise in -1000..1000; z 0..1000 (500
        neutral, up above it). An axis sent as INT16_MAX is not used: neutral."""

        full, half = MANUAL_CONTROL_FULL, MANUAL_CONTROL_FULL // 2
        x, y, z, r = (c if v == AXIS_INVALID else v for v, c in ((x, 0), (y, 0), (z, half), (r, 0)))
        self._last = (x, y, z)
        hx, hy, hz = self._held
        if self._back_since_hold:
            x, y, z = x + hx, y + hy, z + hz
        else:  # held input alone until every held stick has been back at neutral
            back = max(abs(x), abs(y), abs(z - half)) < HOLD_DEADBAND
            self._back_since_hold = back
            x, y, z = hx, hy, hz + half

        def axis(value: int, centre: int, span: int) -> float:
            return _clamp(self.gain * (value - centre) / span)

        self.sticks = Sticks(
            axis(x, 0, full), axis(y, 0, full), axis(z, half, half), axis(r, 0, full)
        )
        self.heard_at = now

    def rc_override(self, channels: dict[int, float], now: float) -> None:
        """RC_CHANNELS_OVERRIDE: ``channels`` maps ArduSub's channel numbers (3 throttle,
        4 yaw, 5 forward, 6 lateral) to normalised values; a missing channel is released
        (neutral: this vehicle has no radio to fall back to)."""
        self.sticks = Sticks(
            channels.get(5, 0.0), channels.get(6, 0.0), channels.get(3, 0.0), channels.get(4, 0.0)
        )
        self.heard_at = now

    def neutral(self) -> None:
        """Every stick back to neutral and no input held (the pilot failsafe, a disarm)."""
        self.sticks = Sticks()
        self._held = (0, 0, 0)
        self._back_since_hold = True


def pwm_to_stick(pwm: int) -> float:
    """A channel's PWM as a normalised stick: 1500 +- 400 us to -1..1 (clamped)."""
    return _clamp((pwm - PWM_NEUTRAL) / PWM_SPAN)
