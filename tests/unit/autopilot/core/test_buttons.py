"""The button map: ArduSub's BTNn_FUNCTION / BTNn_SFUNCTION defaults and numbers, the edges of
a frame's buttons, shift, and the refusal of a function the vehicle does not have."""

import pytest

from autopilot.core.buttons import BUTTON_COUNT, ButtonMap, Function, Press
from autopilot.core.parameters import apply_parameter, field_of


def bits(*buttons: int) -> int:
    return sum(1 << b for b in buttons)


@pytest.mark.timeout(10)
def test_the_defaults_are_ardusubs_for_the_functions_this_vehicle_has():
    m = ButtonMap()
    assert len(m.parameters()) == 2 * BUTTON_COUNT == 64
    fn = [m.button(n).function for n in range(16)]
    assert fn[1:7] == [
        Function.MODE_MANUAL, Function.MODE_DEPTH_HOLD, Function.MODE_STABILIZE,
        Function.DISARM, Function.SHIFT, Function.ARM,
    ]  # fmt: skip
    assert fn[8] is Function.INPUT_HOLD_SET
    assert fn[11:13] == [Function.GAIN_INC, Function.GAIN_DEC]
    # ArduSub's mount (7, 9, 10), lights (13, 14) and pitch/roll trims (shift 11-14): none here
    assert {fn[n] for n in (0, 7, 9, 10, 13, 14, 15)} == {Function.NONE}
    assert all(m.button(n).shift_function is Function.NONE for n in range(BUTTON_COUNT))
    assert field_of(m, "BTN31_FUNCTION") is Function.NONE
    spec = next(s for s in m.parameters() if s.name == "BTN7_FUNCTION")
    assert "mount_center is not here" in spec.description and "42 gain_inc" in spec.description


@pytest.mark.timeout(10)
def test_a_press_is_an_edge_and_a_held_button_is_marked_held():
    m = ButtonMap()
    assert m.frame(bits(6)) == [Press(6, Function.ARM, held=False)]
    assert m.frame(bits(6)) == [Press(6, Function.ARM, held=True)]
    assert m.frame(0) == []  # released
    assert m.frame(bits(6, 4)) == [
        Press(4, Function.DISARM, held=False), Press(6, Function.ARM, held=False),
    ]  # fmt: skip  # in button order, as ArduSub walks them


@pytest.mark.timeout(10)
def test_shift_held_gives_every_button_its_shift_function():
    m = ButtonMap()
    apply_parameter(m, "BTN11_SFUNCTION", 2)  # arm_toggle under shift
    assert [p.function for p in m.frame(bits(11))] == [Function.GAIN_INC]
    m.frame(0)
    presses = m.frame(bits(5, 11))  # button 5 is shift
    assert [p.function for p in presses] == [Function.NONE, Function.ARM_TOGGLE]


@pytest.mark.timeout(10)
def test_the_buttons2_extension_reaches_buttons_16_to_31():
    m = ButtonMap()
    apply_parameter(m, "BTN20_FUNCTION", 43)
    assert m.frame(bits(20)) == [Press(20, Function.GAIN_DEC, held=False)]
    assert m.frame(1 << 40) == []  # beyond ArduSub's 32: ignored


@pytest.mark.timeout(10)
@pytest.mark.parametrize(
    ("number", "named"),
    [
        (21, "mount_center (21): this vehicle has no camera or camera mount"),
        (33, "lights1_dimmer (33): this vehicle has no lights"),
        (46, "trim_pitch_inc (46): this vehicle has no roll or pitch axis"),
        (44, "trim_roll_inc (44): this vehicle has no roll or pitch axis"),
        (53, "relay_1_toggle (53): this vehicle has no relays"),
        (10, "mode_circle (10): this vehicle does not fly that mode"),
        (108, "script_1 (108)"),
        (30, "30 is not one of ArduSub's button functions"),
    ],
)
def test_a_function_the_vehicle_lacks_is_refused_naming_it(number, named):
    m = ButtonMap()
    with pytest.raises(ValueError, match=named.replace("(", r"\(").replace(")", r"\)")):
        apply_parameter(m, "BTN3_FUNCTION", number)
    assert m.button(3).function is Function.MODE_STABILIZE  # nothing changed


@pytest.mark.timeout(10)
def test_every_function_this_vehicle_has_can_be_set():
    m = ButtonMap()
    for f in Function:
        apply_parameter(m, "BTN15_SFUNCTION", f.value)
        assert m.button(15).shift_function is f
