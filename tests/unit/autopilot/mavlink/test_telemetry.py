"""The telemetry ArduSub's users read: VFR_HUD, SCALED_PRESSURE2, SERVO_OUTPUT_RAW,
BATTERY_STATUS and SYS_STATUS's battery, built from a real Onboard and sent through real
MAVLink 2 bytes, so every field also survives its wire type."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.controller import ControlOutput
from autopilot.core.depth_sensor import PASCAL_PER_METRE, SURFACE_PRESSURE_HPA
from autopilot.mavlink import telemetry
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.telemetry.vfr_hud import heave_capacity
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.motor_frames import FRAMES
from auvlink.records import BatteryReading, NavFix
from auvlink.vehicle import load_vehicle

AUV = load_vehicle("auv")
CAPACITY = heave_capacity(AUV)
ZERO = (0.0, 0.0, 0.0, 0.0)


def wire(msg):
    """The message as a ground station decodes it."""
    sender = mavlink.MAVLink(None, 1, 1)
    return mavlink.MAVLink(None, 255, 190).parse_buffer(msg.pack(sender))[0]


def sent(v: Onboard, name: str):
    msg = telemetry.build(name, v)
    return None if msg is None else wire(msg)


def flying(position=(1.0, 2.0, 7.5, 0.5), velocity=(0.3, -0.4, 0.2, 0.0), request=ZERO, armed=True):
    v = Onboard.build(AUV)
    v.sim_t = 12.5
    v.fix = NavFix(v.sim_t, *position)
    v.output = ControlOutput(v.sim_t, request, request, (0.0,) * 8, False, position, velocity, ZERO)
    v.commander.armed = armed
    return v


def param_set(v: Onboard, name: str, value: float):
    msg = mavlink.MAVLink_param_set_message(1, 1, name.encode(), value, 9)
    return v.params.handle(wire(msg), 0.0)


# --- VFR_HUD ---------------------------------------------------------------------------------


def test_vfr_hud_reports_depth_climb_and_speed_up_positive():
    hud = sent(flying(), "VFR_HUD")
    assert hud.alt == pytest.approx(-7.5)
    assert hud.climb == pytest.approx(-0.2)  # descending at 0.2 m/s
    assert hud.groundspeed == pytest.approx(0.5)  # horizontal only: hypot(0.3, 0.4)
    assert hud.airspeed == hud.groundspeed  # ArduPilot without an airspeed sensor
    assert hud.heading == int(math.degrees(0.5))


@pytest.mark.parametrize(
    ("psi", "heading"), [(0.0, 0), (-0.02, 358), (math.pi, 180), (2 * math.pi - 1e-6, 359)]
)
def test_vfr_hud_heading_is_whole_degrees_0_to_359(psi, heading):
    assert sent(flying(position=(0.0, 0.0, 1.0, psi)), "VFR_HUD").heading == heading


@pytest.mark.parametrize(
    ("heave", "throttle"),
    [(0.0, 50), (-CAPACITY, 100), (CAPACITY, 0), (-CAPACITY / 2, 75), (-3 * CAPACITY, 100)],
)
def test_vfr_hud_throttle_is_neutral_at_zero_vertical_thrust(heave, throttle):
    """ArduSub's throttle: 0.5 at no vertical thrust, up (negative z force) above it."""
    assert sent(flying(request=(10.0, 20.0, heave, 5.0)), "VFR_HUD").throttle == throttle


def test_vfr_hud_throttle_is_zero_disarmed_and_nothing_before_a_first_estimate():
    assert sent(flying(request=(0.0, 0.0, -100.0, 0.0), armed=False), "VFR_HUD").throttle == 0
    assert telemetry.build("VFR_HUD", Onboard.build(AUV)) is None


# --- SCALED_PRESSURE2 ------------------------------------------------------------------------


def pressure(v: Onboard, depth: float) -> float:
    v.fix = NavFix(v.sim_t, 0.0, 0.0, depth, 0.0)
    return sent(v, "SCALED_PRESSURE2").press_abs


def test_pressure_grows_by_rho_g_per_metre_of_depth():
    v = flying()
    assert pressure(v, 0.0) == pytest.approx(SURFACE_PRESSURE_HPA)
    per_metre = [pressure(v, d + 1.0) - pressure(v, d) for d in (0.0, 10.0, 500.0)]
    assert per_metre == pytest.approx([PASCAL_PER_METRE / 100.0] * 3, rel=1e-5)
    assert pressure(v, -0.5) == pytest.approx(SURFACE_PRESSURE_HPA)  # out of the water: air


def test_ardusubs_own_arithmetic_gets_the_depth_back_for_any_water():
    """AP_Baro: depth = (ground pressure - pressure) / 9800 / BARO_SPEC_GRAV (altitude up)."""
    v = flying()
    for gravity in (1.0, 1.024):
        assert not [
            m for m in param_set(v, "BARO_SPEC_GRAV", gravity) if m.get_type() == "STATUSTEXT"
        ]
        p = pressure(v, 42.0)
        depth = (p - SURFACE_PRESSURE_HPA) * 100.0 / 9800.0 / gravity
        assert depth == pytest.approx(42.0, abs=1e-3)
    assert pressure(v, 1.0) - pressure(v, 0.0) == pytest.approx(98.0 * 1.024, rel=1e-5)


def test_an_absurd_specific_gravity_is_refused_and_the_pressure_unchanged():
    v = flying()
    before = pressure(v, 10.0)
    answers = param_set(v, "BARO_SPEC_GRAV", 13.6)  # mercury
    assert any(m.get_type() == "STATUSTEXT" for m in answers)
    assert pressure(v, 10.0) == before


def test_no_pressure_without_a_fix_and_a_plausible_temperature():
    v = Onboard.build(AUV)
    assert telemetry.build("SCALED_PRESSURE2", v) is None
    assert 0 <= sent(flying(), "SCALED_PRESSURE2").temperature <= 3000  # cdegC


# --- SERVO_OUTPUT_RAW ------------------------------------------------------------------------


def servos(v: Onboard) -> list[int]:
    out = sent(v, "SERVO_OUTPUT_RAW")
    return [getattr(out, f"servo{n}_raw") for n in range(1, 17)]


def test_disarmed_every_thruster_is_neutral_and_unused_outputs_are_zero():
    v = flying(armed=False)
    v.thruster_commands = []
    assert servos(v) == [1500] * 8 + [0] * 8


def test_pwm_spans_1100_to_1900_and_is_mirrored_where_the_motor_points_the_other_way():
    v = flying()
    v.thruster_commands = [1.0, -1.0, 0.5, -0.25, 1.0, -1.0, 0.0, 0.1]
    # front-right and front-left push opposite to ArduSub's motors 1 and 2
    assert servos(v)[:8] == [1100, 1900, 1700, 1400, 1900, 1100, 1500, 1540]


def _ardusub_outputs(force) -> list[int]:
    """The PWM of a body force through the real allocation, in ArduSub's motor order."""
    v = flying()
    allocator = v.controller.allocator
    v.thruster_commands = allocator.normalised(allocator.allocate(force).thrust)
    return servos(v)[:8]


@pytest.mark.parametrize(
    ("force", "factor"),
    [((100.0, 0.0, 0.0, 0.0), "forward"), ((0.0, 100.0, 0.0, 0.0), "lateral"),
     ((0.0, 0.0, 0.0, 50.0), "yaw"), ((0.0, 0.0, -200.0, 0.0), "throttle")],
)  # fmt: skip
def test_pwm_order_matches_ardusubs_motor_numbers(force, factor):
    """ArduSub drives motor N by its factor times the demand: a pure surge, sway, yaw or
    climb must move each output the way that motor's factor says (throttle positive up)."""
    outputs = _ardusub_outputs(force)
    for motor, pwm_us in enumerate(outputs, start=1):
        f = getattr(FRAMES["vectored-6dof"][motor], factor)
        if f == 0:
            assert abs(pwm_us - 1500) <= 1, (motor, pwm_us)
        else:
            assert (pwm_us - 1500) * f > 10, (motor, pwm_us, f)


def test_a_vehicle_without_motor_numbers_reports_its_own_order():
    plain = replace(
        AUV,
        frame=None,
        thrusters=tuple(replace(t, motor=None, motor_direction=1) for t in AUV.thrusters),
    )
    v = Onboard.build(plain)
    v.commander.armed = True
    v.thruster_commands = [0.5] + [0.0] * 7
    assert servos(v)[:2] == [1700, 1500]


# --- BATTERY_STATUS and SYS_STATUS -----------------------------------------------------------

READING = BatteryReading(
    12.0, 47.25, 18.5, 12_345.0, 2.1e6, 79, mavlink.MAV_BATTERY_CHARGE_STATE_OK
)


def test_no_battery_status_before_a_reading_and_the_reading_after():
    v = flying()
    assert telemetry.build("BATTERY_STATUS", v) is None
    v.battery = READING
    b = sent(v, "BATTERY_STATUS")
    assert b.voltages[0] == 47250 and b.voltages[1] == 0xFFFF
    assert (b.current_battery, b.current_consumed, b.battery_remaining) == (1850, 12345, 79)
    assert b.charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_OK


def test_battery_status_charge_state_is_the_failsafes_or_the_batterys_worse_one():
    v = flying()
    v.failsafes.battery_received(replace(READING, consumed_mah=55_000.0))  # 5 Ah left
    assert v.failsafes.check(0.0, armed=True)
    v.battery = READING
    assert sent(v, "BATTERY_STATUS").charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_CRITICAL
    v.battery = replace(READING, charge_state=mavlink.MAV_BATTERY_CHARGE_STATE_FAILED)
    assert sent(v, "BATTERY_STATUS").charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_FAILED


BATTERY_BIT = mavlink.MAV_SYS_STATUS_SENSOR_BATTERY


def test_sys_status_has_the_battery_fields_and_a_healthy_battery_bit():
    v = flying()
    s = sent(v, "SYS_STATUS")
    assert s.onboard_control_sensors_present & BATTERY_BIT
    assert not s.onboard_control_sensors_health & BATTERY_BIT  # no reading yet
    assert (s.voltage_battery, s.current_battery, s.battery_remaining) == (0xFFFF, -1, -1)
    v.battery = READING
    s = sent(v, "SYS_STATUS")
    assert (s.voltage_battery, s.current_battery, s.battery_remaining) == (47250, 1850, 79)
    assert s.onboard_control_sensors_health & BATTERY_BIT
    v.sim_t = READING.t + 10.0  # readings stopped coming
    assert not sent(v, "SYS_STATUS").onboard_control_sensors_health & BATTERY_BIT


def test_sys_status_battery_unhealthy_once_the_failsafe_tripped_and_absent_without_one():
    v = flying()
    v.battery = READING
    v.failsafes.battery_received(replace(READING, consumed_mah=50_000.0))
    assert v.failsafes.check(0.0, armed=True)
    assert not sent(v, "SYS_STATUS").onboard_control_sensors_health & BATTERY_BIT
    plain = Onboard.build(replace(AUV, battery=None))
    assert not sent(plain, "SYS_STATUS").onboard_control_sensors_present & BATTERY_BIT


def test_batt_monitor_0_takes_the_battery_out_of_sys_status_and_battery_status():
    v = flying()
    v.battery = READING
    v.params.set("BATT_MONITOR", 0)
    s = sent(v, "SYS_STATUS")
    assert not s.onboard_control_sensors_present & BATTERY_BIT
    assert (s.voltage_battery, s.current_battery, s.battery_remaining) == (0xFFFF, -1, -1)
    assert telemetry.build("BATTERY_STATUS", v) is None
    v.params.set("BATT_MONITOR", 7)
    assert sent(v, "SYS_STATUS").onboard_control_sensors_health & BATTERY_BIT


def test_sys_status_has_no_leak_or_enclosure_bits_as_ardusubs_has_none():
    v = flying()
    v.failsafes.leak_received(1.0, True)
    v.failsafes.check(0.0, armed=True)
    s = sent(v, "SYS_STATUS")
    assert not s.onboard_control_sensors_present & mavlink.MAV_SYS_STATUS_EXTENSION_USED
    assert s.onboard_control_sensors_present_extended == 0
    assert not s.onboard_control_sensors_present & mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE


def test_every_new_message_is_streamed_by_default():
    names = {s.name for s in telemetry.DEFAULT_STREAMS}
    assert {"VFR_HUD", "SCALED_PRESSURE2", "SERVO_OUTPUT_RAW", "BATTERY_STATUS"} <= names


# --- POSITION_TARGET_LOCAL_NED ---------------------------------------------------------------


def test_position_target_is_not_sent_while_the_navigation_failsafe_holds():
    v = flying()
    v.failsafes.fix_received(0.0)
    v.commander.observe(v.output.position)
    v.commander.armed = False
    assert v.commander.set_mode(Mode.POSHOLD).accepted and v.commander.arm().accepted
    assert v.commander.reference(v.sim_t, v.fix) is not None
    assert sent(v, "POSITION_TARGET_LOCAL_NED").x == pytest.approx(1.0)
    for change in v.failsafes.check(100.0, armed=True):
        v.commander.failsafe(change)
    assert v.failsafes.nav_latched and v.commander.reference(v.sim_t, v.fix) is None
    assert sent(v, "POSITION_TARGET_LOCAL_NED") is None


# --- GPS_RAW_INT and SYS_STATUS's GPS bit -----------------------------------------------------


def test_gps_raw_int_is_streamed_and_says_no_gps():
    """The position is the simulator's navigation fix, not a GPS: fix_type NO_GPS, no
    satellites, as ArduPilot streams it without a GPS (DroneKit's wait_ready needs it)."""
    v = flying()
    assert "GPS_RAW_INT" in {s.name for s in v.streams.streams}
    gps = sent(v, "GPS_RAW_INT")
    assert gps.fix_type == mavlink.GPS_FIX_TYPE_NO_GPS
    assert gps.satellites_visible == 0
    assert gps.eph == gps.epv == 0xFFFF
    assert gps.time_usec == int(v.sim_t * 1e6)


def test_sys_status_claims_no_gps_without_one():
    v = flying()
    v.failsafes.last_fix = 12.0  # a fix has arrived
    status = sent(v, "SYS_STATUS")
    gps = mavlink.MAV_SYS_STATUS_SENSOR_GPS
    assert not status.onboard_control_sensors_present & gps
    assert not status.onboard_control_sensors_health & gps
    assert status.onboard_control_sensors_health & mavlink.MAV_SYS_STATUS_PREARM_CHECK


# --- GLOBAL_POSITION_INT --------------------------------------------------------------------


def test_global_position_alt_is_above_the_surface_and_relative_alt_above_home():
    v = flying(position=(1.0, 2.0, 7.5, 0.5))
    assert v.commander.set_home((0.0, 0.0, 2.0)).accepted
    pos = sent(v, "GLOBAL_POSITION_INT")
    assert pos.alt == -7500 and pos.relative_alt == -5500  # ArduSub's: AMSL, and above home


def test_global_position_alt_at_the_surface_is_known_not_zero():
    """DroneKit's listener keeps global_frame.alt None until an alt that is not 0."""
    pos = sent(flying(position=(1.0, 2.0, 0.0, 0.5)), "GLOBAL_POSITION_INT")
    assert pos.alt == -1 and pos.relative_alt == 0
