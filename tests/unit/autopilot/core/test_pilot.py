"""Pilot input: ArduSub's scaling of MANUAL_CONTROL and RC channels into normalised sticks."""

import pytest

from autopilot.core.parameters import apply_parameter
from autopilot.core.pilot import AXIS_INVALID, PilotInput, Sticks, pwm_to_stick


def test_manual_control_is_scaled_by_the_joystick_gain_as_ardusub_does():
    pilot = PilotInput()  # JS_GAIN_DEFAULT 0.5: a full stick is half a full RC channel
    pilot.manual_control(1000, -1000, 1000, 500, now=1.0)
    assert pilot.sticks == Sticks(0.5, -0.5, 0.5, 0.25)
    assert pilot.heard_at == 1.0
    apply_parameter(pilot, "JS_GAIN_DEFAULT", 1.0)
    pilot.manual_control(1000, 0, 0, 0, now=2.0)
    assert pilot.sticks == Sticks(1.0, 0.0, -1.0, 0.0)  # z 0: full down


def test_z_500_is_neutral_and_an_invalid_axis_is_neutral():
    pilot = PilotInput()
    pilot.manual_control(AXIS_INVALID, 0, 500, AXIS_INVALID, now=0.0)
    assert pilot.sticks.neutral


def test_out_of_range_values_are_clamped_to_full_stick():
    pilot = PilotInput()
    apply_parameter(pilot, "JS_GAIN_DEFAULT", 1.0)
    pilot.manual_control(30000, -30000, -20000, 5000, now=0.0)
    assert pilot.sticks == Sticks(1.0, -1.0, -1.0, 1.0)


@pytest.mark.parametrize(
    ("pwm", "stick"), [(1500, 0.0), (1900, 1.0), (1100, -1.0), (1700, 0.5), (2500, 1.0), (0, -1.0)]
)
def test_rc_pwm_is_1500_plus_minus_400(pwm, stick):
    assert pwm_to_stick(pwm) == pytest.approx(stick)


def test_rc_override_maps_ardusub_channels_and_missing_ones_are_neutral():
    pilot = PilotInput()
    pilot.rc_override({5: 0.5, 4: -0.25}, now=3.0)
    assert pilot.sticks == Sticks(forward=0.5, lateral=0.0, throttle=0.0, yaw=-0.25)


def test_pilot_speeds_come_in_ardusub_units():
    pilot = PilotInput()
    apply_parameter(pilot, "PILOT_SPEED_UP", 80.0)  # cm/s
    assert pilot.speed_up == 0.8 and pilot.speed_down == 0.8  # DN 0: the UP speed
    apply_parameter(pilot, "PILOT_SPEED_DN", 30.0)
    assert pilot.speed_down == 0.3
