"""The gamepad's buttons: what each one does, set by BTNn_FUNCTION and BTNn_SFUNCTION.

QGroundControl's ArduSub joystick sends the raw state of every button in MANUAL_CONTROL (bit i
is button i while it is down: ``buttons`` the first 16, ``buttons2`` the next 16) and leaves
their meaning to the vehicle (QGC Joystick.cc). ArduSub 4.5 gives each of 32 buttons a function
and a shift function, numbered as AP_JSButton's ``button_function_t``; a frame in which any
button whose function is *shift* is down uses the shift functions (joystick.cpp,
transform_manual_control_to_rc_override). Every button that is down is handed to
``handle_jsbutton_press`` with ``held`` (it was down in the last frame too): the toggles and
steps act on the press alone, arm, disarm and the modes are asked for again while held (here
only when the state differs, so a held button is silent). ArduSub's arm_toggle flips on every
frame it is held; here it acts on the press, so a held button does not flicker the thrusters.

What each function does is ``autopilot/core/button_actions.py``. This vehicle has the
functions of ``Function``; the camera mount, the lights, the relays, the servos, roll and pitch
(trims, roll_pitch_toggle), scripting and the modes it does not fly (CIRCLE, ACRO, SURFTRAK) it
has not, and a parameter set to one of those is refused: naming it, or as out of range for
those numbered above the last function here (input_hold_set, 48). ArduSub's default map
(default_js_buttons) is kept for the functions it has; the buttons ArduSub gives the mount, the
lights or the trims are *none* here.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from autopilot.core.parameters import ParamSpec, apply_defaults, declare
from auvlink.mavlink.modes import Mode

BUTTON_COUNT = 32
"""ArduSub 4.5: 16 buttons in MANUAL_CONTROL.buttons, 16 more in its buttons2 extension."""


class Function(IntEnum):
    """The button functions this vehicle has, with ArduSub's numbers (AP_JSButton.h)."""

    NONE = 0
    SHIFT = 1
    ARM_TOGGLE = 2
    ARM = 3
    DISARM = 4
    MODE_MANUAL = 5
    MODE_STABILIZE = 6
    MODE_DEPTH_HOLD = 7
    MODE_POSHOLD = 8
    MODE_AUTO = 9
    MODE_GUIDED = 11
    GAIN_TOGGLE = 41
    GAIN_INC = 42
    GAIN_DEC = 43
    INPUT_HOLD_SET = 48


MODES = {
    Function.MODE_MANUAL: Mode.MANUAL,
    Function.MODE_STABILIZE: Mode.STABILIZE,
    Function.MODE_DEPTH_HOLD: Mode.ALT_HOLD,
    Function.MODE_POSHOLD: Mode.POSHOLD,
    Function.MODE_AUTO: Mode.AUTO,
    Function.MODE_GUIDED: Mode.GUIDED,
}
"""Each mode button and the mode it enters (k_mode_depth_hold is ALT_HOLD)."""


def _numbered(first: int, names: str) -> dict[int, str]:
    return {first + i: name for i, name in enumerate(names.split())}


ABSENT: dict[int, tuple[str, str]] = {
    **{n: (name, "this vehicle does not fly that mode") for n, name in (
        (10, "mode_circle"), (12, "mode_acro"), (13, "mode_surftrak"))},
    **{n: (name, "this vehicle has no camera or camera mount") for n, name in _numbered(
        21, "mount_center mount_tilt_up mount_tilt_down camera_trigger camera_source_toggle "
        "mount_pan_right mount_pan_left").items()},
    **{n: (name, "this vehicle has no lights") for n, name in _numbered(
        31, "lights1_cycle lights1_brighter lights1_dimmer lights2_cycle lights2_brighter "
        "lights2_dimmer").items()},
    **{n: (name, "this vehicle has no roll or pitch axis") for n, name in _numbered(
        44, "trim_roll_inc trim_roll_dec trim_pitch_inc trim_pitch_dec").items()},
    49: ("roll_pitch_toggle", "this vehicle has no roll or pitch axis"),
    **{n: (name, "this vehicle has no relays") for n, name in _numbered(
        51, "relay_1_on relay_1_off relay_1_toggle relay_2_on relay_2_off relay_2_toggle "
        "relay_3_on relay_3_off relay_3_toggle").items()},
    **{n: (name, "this vehicle has no servos") for n, name in _numbered(
        61, "servo_1_inc servo_1_dec servo_1_min servo_1_max servo_1_center servo_2_inc "
        "servo_2_dec servo_2_min servo_2_max servo_2_center servo_3_inc servo_3_dec "
        "servo_3_min servo_3_max servo_3_center servo_1_min_momentary servo_1_max_momentary "
        "servo_1_min_toggle servo_1_max_toggle servo_2_min_momentary servo_2_max_momentary "
        "servo_2_min_toggle servo_2_max_toggle servo_3_min_momentary servo_3_max_momentary "
        "servo_3_min_toggle servo_3_max_toggle").items()},
    **{n: (name, "ArduSub leaves it unimplemented, as this vehicle does") for n, name in
        _numbered(91, "custom_1 custom_2 custom_3 custom_4 custom_5 custom_6").items()},
    **{n: (name, "this vehicle has no relays") for n, name in _numbered(
        101, "relay_4_on relay_4_off relay_4_toggle relay_1_momentary relay_2_momentary "
        "relay_3_momentary relay_4_momentary").items()},
    **{n: (name, "this vehicle runs no scripts") for n, name in _numbered(
        108, "script_1 script_2 script_3 script_4").items()},
}  # fmt: skip
"""ArduSub's other functions (AP_JSButton.cpp @Values), and why this vehicle has none."""
HIGHEST_FUNCTION = max(Function)
"""The parameters' upper bound: every declared bound is a value the vehicle takes, so ArduSub's
functions above it (relays, servos, scripting) are refused as out of range."""


def function_here(value: float) -> Function:
    """A BTNn_FUNCTION value as this vehicle's function; ValueError naming ArduSub's function
    (and why it is not here) for one it does not have."""
    number = int(value)
    if number in ABSENT:
        name, why = ABSENT[number]
        raise ValueError(f"button function {name} ({number}): {why}")
    try:
        return Function(number)
    except ValueError:
        raise ValueError(f"{number} is not one of ArduSub's button functions") from None


VALUES = ", ".join(f"{f.value} {f.name.lower()}" for f in Function)
ARDUSUB_DEFAULTS: dict[int, tuple[int, int]] = {
    1: (5, 0), 2: (7, 0), 3: (6, 0), 4: (4, 0), 5: (1, 0), 6: (3, 0), 7: (21, 0),
    8: (48, 0), 9: (23, 27), 10: (22, 26), 11: (42, 47), 12: (43, 46), 13: (33, 45),
    14: (32, 44),
}  # fmt: skip
"""ArduSub's default_js_buttons: (function, shift function) by button; the rest are none."""


def _default_here(number: int) -> int:
    return 0 if number in ABSENT else number


def _declarations() -> tuple[ParamSpec, ...]:
    specs = []
    for n in range(BUTTON_COUNT):
        ardusub = ARDUSUB_DEFAULTS.get(n, (0, 0))
        for (kind, what), theirs in zip(
            (("FUNCTION", "function"), ("SFUNCTION", "shift_function")), ardusub, strict=True
        ):
            note = (
                f"; ArduSub's default {ABSENT[theirs][0]} is not here" if theirs in ABSENT else ""
            )
            specs.append(
                declare(
                    f"BTN{n}_{kind}", _default_here(theirs), 0, HIGHEST_FUNCTION, "",
                    f"button {n} {what.replace('_', ' ')}: {VALUES}; ArduSub's others are "
                    f"refused{note}",
                    integer=True, field=f"map.btn{n}.{what}", convert=function_here,
                )
            )  # fmt: skip
    return tuple(specs)


PARAMETERS = _declarations()


@dataclass(slots=True)
class Button:
    """One button's function and shift function."""

    function: Function = Function.NONE
    shift_function: Function = Function.NONE


@dataclass(frozen=True)
class Press:
    """A button down in this frame: the function it has now, and whether it was down in the
    last frame too."""

    button: int
    function: Function
    held: bool


class ButtonMap:
    """The functions of the buttons (fields set by ``PARAMETERS``) and the last frame's state."""

    def __init__(self) -> None:
        self.map: dict[str, Button] = {f"btn{n}": Button() for n in range(BUTTON_COUNT)}
        self.previous = 0
        """The buttons down in the last frame (bit n: button n)."""
        apply_defaults(self)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def button(self, n: int) -> Button:
        return self.map[f"btn{n}"]

    def frame(self, down: int) -> list[Press]:
        """The presses of one MANUAL_CONTROL frame (``down``: bit n set while button n is down),
        in button order, under the shift functions if any shift button is down."""
        down &= (1 << BUTTON_COUNT) - 1
        buttons = [self.button(n) for n in range(BUTTON_COUNT)]
        shift = any(down >> n & 1 and b.function is Function.SHIFT for n, b in enumerate(buttons))
        presses = [
            Press(n, b.shift_function if shift else b.function, bool(self.previous >> n & 1))
            for n, b in enumerate(buttons)
            if down >> n & 1
        ]
        self.previous = down
        return presses
