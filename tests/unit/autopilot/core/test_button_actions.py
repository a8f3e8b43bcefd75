"""What each button function does to a real commander, on a press and while held, as
ArduSub's handle_jsbutton_press."""

import pytest

from autopilot.core.button_actions import pilot_buttons
from autopilot.core.commander import Commander
from autopilot.core.failsafe import Failsafes
from autopilot.core.mission import MissionLimits
from autopilot.core.parameters import apply_parameter
from auvlink.mavlink.modes import Mode

ARM, DISARM, SHIFT, MANUAL, DEPTH_HOLD, STABILIZE = 6, 4, 5, 1, 2, 3
GAIN_INC, GAIN_DEC, INPUT_HOLD = 11, 12, 8


def bits(*buttons: int) -> int:
    return sum(1 << b for b in buttons)


def vehicle() -> Commander:
    fs = Failsafes(nav_timeout=1.0)
    fs.fix_received(0.0)
    c = Commander(MissionLimits(), fs)
    c.observe((0.0, 0.0, 5.0, 0.0))
    return c


def texts(c: Commander, *frames: int) -> list[str]:
    return [o.text for down in frames for o in pilot_buttons(c, down)]


@pytest.mark.timeout(10)
def test_the_arm_and_disarm_buttons_arm_and_disarm_on_the_press():
    c = vehicle()
    assert texts(c, bits(ARM)) == ["Armed"] and c.armed
    assert texts(c, bits(ARM), bits(ARM), 0) == []  # held: nothing more to do or say
    assert texts(c, bits(DISARM)) == ["Disarmed"] and not c.armed


@pytest.mark.timeout(10)
def test_a_held_arm_button_asks_again_silently_as_ardusubs_does():
    c = vehicle()
    pilot_buttons(c, bits(ARM))
    c.disarm()  # e.g. a failsafe, while the pilot holds the button
    assert texts(c, bits(ARM)) == [] and c.armed


@pytest.mark.timeout(10)
def test_a_refused_arm_is_said_once_per_press():
    c = Commander(MissionLimits(), Failsafes(nav_timeout=1.0))  # no fix yet
    said = pilot_buttons(c, bits(ARM))
    assert [(o.accepted, o.text) for o in said] == [(False, "Arming refused: no navigation fix")]
    assert texts(c, bits(ARM), bits(ARM)) == [] and not c.armed


@pytest.mark.timeout(10)
def test_arm_toggle_flips_once_per_press_not_per_frame():
    c = vehicle()
    apply_parameter(c.pilot.buttons, "BTN0_FUNCTION", 2)
    assert texts(c, bits(0), bits(0), bits(0)) == ["Armed"] and c.armed
    assert texts(c, 0, bits(0)) == ["Disarmed"] and not c.armed


@pytest.mark.timeout(10)
def test_the_mode_buttons_enter_their_modes():
    c = vehicle()
    assert texts(c, bits(DEPTH_HOLD)) == ["Mode ALT_HOLD"] and c.mode is Mode.ALT_HOLD
    assert texts(c, bits(DEPTH_HOLD)) == []  # held, already there
    assert texts(c, bits(STABILIZE)) == ["Mode STABILIZE"] and c.mode is Mode.STABILIZE
    assert texts(c, bits(MANUAL)) == ["Mode MANUAL"] and c.mode is Mode.MANUAL
    for number, mode in ((8, Mode.POSHOLD), (11, Mode.GUIDED)):
        apply_parameter(c.pilot.buttons, "BTN15_FUNCTION", number)
        pilot_buttons(c, 0)
        pilot_buttons(c, bits(15))
        assert c.mode is mode


@pytest.mark.timeout(10)
def test_the_auto_button_without_a_mission_is_refused_out_loud():
    c = vehicle()
    apply_parameter(c.pilot.buttons, "BTN15_FUNCTION", 9)
    said = pilot_buttons(c, bits(15))
    assert [(o.accepted, o.text) for o in said] == [(False, "AUTO refused: no mission")]
    assert c.mode is Mode.MANUAL


@pytest.mark.timeout(10)
def test_gain_up_and_down_step_through_js_gain_steps_and_stop_at_the_ends():
    c = vehicle()  # JS_GAIN_DEFAULT 0.5, MIN 0.25, MAX 1.0, STEPS 4: steps of 0.25
    assert texts(c, bits(GAIN_INC)) == ["#Gain is 75%"] and c.pilot.gain == 0.75
    assert texts(c, bits(GAIN_INC)) == [] and c.pilot.gain == 0.75  # held: one step a press
    for _ in range(3):
        pilot_buttons(c, 0)
        pilot_buttons(c, bits(GAIN_INC))
    assert c.pilot.gain == 1.0
    for _ in range(5):
        pilot_buttons(c, 0)
        pilot_buttons(c, bits(GAIN_DEC))
    assert c.pilot.gain == 0.25


@pytest.mark.timeout(10)
def test_with_one_gain_step_the_buttons_give_js_gain_default():
    c = vehicle()
    apply_parameter(c.pilot, "JS_GAIN_STEPS", 1)
    apply_parameter(c.pilot, "JS_GAIN_DEFAULT", 0.6)
    c.pilot.gain = 0.3
    pilot_buttons(c, bits(GAIN_INC))
    assert c.pilot.gain == 0.6


@pytest.mark.timeout(10)
def test_gain_toggle_goes_to_half_then_full():
    c = vehicle()
    apply_parameter(c.pilot.buttons, "BTN0_FUNCTION", 41)
    assert texts(c, bits(0), 0, bits(0)) == ["#Gain: 50%", "#Gain: 100%"]
    assert c.pilot.gain == 1.0


@pytest.mark.timeout(10)
def test_input_hold_keeps_the_sticks_until_they_have_been_back_at_neutral():
    c = vehicle()
    pilot_buttons(c, bits(ARM))
    c.pilot.manual_control(600, 0, 800, 0, now=0.0)  # forward and up
    assert texts(c, bits(INPUT_HOLD)) == ["#Input Hold Set"]
    c.pilot.manual_control(0, 400, 500, 0, now=0.1)  # a lateral stick before neutral: held only
    assert (c.pilot.sticks.forward, c.pilot.sticks.lateral) == (0.3, 0.0)
    assert c.pilot.sticks.throttle == pytest.approx(0.3)
    c.pilot.manual_control(0, 0, 500, 0, now=0.2)  # back at neutral: the hold alone
    c.pilot.manual_control(0, 400, 500, 0, now=0.3)  # now the sticks add to it
    assert (c.pilot.sticks.forward, c.pilot.sticks.lateral) == (0.3, 0.2)
    c.pilot.manual_control(30, -20, 520, 0, now=0.35)
    pilot_buttons(c, 0)
    assert texts(c, bits(INPUT_HOLD)) == ["#Input Hold Disabled"]  # the sticks near neutral
    c.pilot.manual_control(0, 0, 500, 0, now=0.4)
    assert c.pilot.sticks.neutral


@pytest.mark.timeout(10)
def test_input_hold_does_nothing_disarmed_and_a_disarm_clears_it():
    c = vehicle()
    c.pilot.manual_control(600, 0, 500, 0, now=0.0)
    assert texts(c, bits(INPUT_HOLD)) == [] and not c.pilot.input_held
    pilot_buttons(c, 0)
    pilot_buttons(c, bits(ARM))
    pilot_buttons(c, bits(INPUT_HOLD))
    assert c.pilot.input_held
    pilot_buttons(c, bits(DISARM))
    assert not c.pilot.input_held


@pytest.mark.timeout(10)
def test_shift_and_a_button_does_the_shift_function_only():
    c = vehicle()
    apply_parameter(c.pilot.buttons, "BTN6_SFUNCTION", 7)  # shift + arm: depth hold
    pilot_buttons(c, bits(SHIFT, ARM))
    assert c.mode is Mode.ALT_HOLD and not c.armed
