"""What the gamepad's button functions do to the vehicle, as ArduSub's handle_jsbutton_press.

Arm, disarm and the modes go through the commander's own entry points (the checks and texts
of a command); the gain and input hold are the pilot's (``autopilot/core/pilot.py``). A press
acts; a button still down in the next frame (``held``) asks again for arm, disarm or its mode
only, as ArduSub does, and silently; the toggles, gain steps and input hold act on the press
alone. Which function each button has is ``autopilot/core/buttons.py``.
"""

from __future__ import annotations

from collections.abc import Callable

from autopilot.core.buttons import MODES, Function, Press
from autopilot.core.commander import Commander, Outcome
from auvlink.mavlink.modes import Mode


def pilot_buttons(commander: Commander, down: int) -> list[Outcome]:
    """One MANUAL_CONTROL frame's buttons (bit n: button n is down) acted on in button order,
    as ArduSub walks them; what to tell the pilot (refusals not accepted)."""
    said = [press(commander, p) for p in commander.pilot.buttons.frame(down)]
    return [outcome for outcome in said if outcome is not None and outcome.text]


def press(commander: Commander, p: Press) -> Outcome | None:
    """Do what button press ``p`` asks of the vehicle, as ArduSub's handle_jsbutton_press;
    what to tell the pilot, or None (nothing to say: a held button asks again silently)."""
    action = ACTIONS.get(p.function)
    return action(commander, p.held) if action is not None else None


Action = Callable[[Commander, bool], Outcome | None]


def _arm(c: Commander, held: bool) -> Outcome | None:
    if held and c.armed:
        return None
    outcome = c.arm()
    return None if held else outcome


def _disarm(c: Commander, held: bool) -> Outcome | None:
    if held and not c.armed:
        return None
    outcome = c.disarm()
    return None if held else outcome


def _arm_toggle(c: Commander, held: bool) -> Outcome | None:
    if held:
        return None
    return c.disarm() if c.armed else c.arm()


def _mode(mode: Mode) -> Action:
    def enter(c: Commander, held: bool) -> Outcome | None:
        if c.mode is mode:
            return None
        outcome = c.set_mode(mode)
        return None if held else outcome

    return enter


def _on_press(act: Callable[[Commander], Outcome | None]) -> Action:
    return lambda c, held: None if held else act(c)


def _gain_toggle(c: Commander) -> Outcome:
    c.pilot.toggle_gain()
    return Outcome(True, f"#Gain: {c.pilot.gain * 100:.0f}%")


def _gain_step(direction: int) -> Callable[[Commander], Outcome]:
    def step(c: Commander) -> Outcome:
        c.pilot.step_gain(direction)
        return Outcome(True, f"#Gain is {c.pilot.gain * 100:.0f}%")

    return step


def _input_hold(c: Commander) -> Outcome | None:
    return Outcome(True, c.pilot.hold_input()) if c.armed else None


ACTIONS: dict[Function, Action] = {
    Function.ARM: _arm,
    Function.DISARM: _disarm,
    Function.ARM_TOGGLE: _arm_toggle,
    **{f: _mode(mode) for f, mode in MODES.items()},
    Function.GAIN_TOGGLE: _on_press(_gain_toggle),
    Function.GAIN_INC: _on_press(_gain_step(+1)),
    Function.GAIN_DEC: _on_press(_gain_step(-1)),
    Function.INPUT_HOLD_SET: _on_press(_input_hold),
}
"""What each function does on a press (``held``: the button was down in the last frame)."""
