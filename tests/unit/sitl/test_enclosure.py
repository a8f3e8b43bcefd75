"""The electronics enclosure in the simulator: the leak and overheat events, the sealed air,
and what its sensors put on the simulator link (real MAVLink bytes, decoded as the autopilot
decodes them)."""

from __future__ import annotations

import random

import pytest
from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink import enclosure as wire
from auvlink.vehicle import load_vehicle
from sitl.dynamics import VehicleModel
from sitl.enclosure import AMBIENT_C, SEALED_PRESSURE_PA
from sitl.events import EnclosureOverheat, EventPlayer, Leak
from sitl.scenario import ScenarioError, parse_scenario
from sitl.sensors import NavSensor

AUV = load_vehicle("auv")


def player(events) -> EventPlayer:
    return EventPlayer(events, VehicleModel(AUV), NavSensor(0), random.Random(0))


def test_a_leak_wets_the_detector_from_its_time_until_it_stops():
    p = player([Leak(10.0, duration=5.0)])
    seen = {}
    for t in (0.0, 9.9, 10.0, 14.9, 15.0, 30.0):
        p.update(t)
        seen[t] = p.enclosure.wet
    assert seen == {0.0: False, 9.9: False, 10.0: True, 14.9: True, 15.0: False, 30.0: False}


def test_an_overheat_ramps_the_air_and_the_sealed_pressure_follows_it():
    p = player([EnclosureOverheat(10.0, rise=40.0, ramp=20.0)])
    p.update(0.0)
    assert (p.enclosure.temperature_c, p.enclosure.pressure_pa) == (AMBIENT_C, SEALED_PRESSURE_PA)
    p.update(20.0)
    assert p.enclosure.temperature_c == pytest.approx(AMBIENT_C + 20.0)
    p.update(40.0)
    hot = AMBIENT_C + 40.0
    assert p.enclosure.temperature_c == pytest.approx(hot)
    assert p.enclosure.pressure_pa == pytest.approx(
        SEALED_PRESSURE_PA * (hot + 273.15) / (AMBIENT_C + 273.15)
    )  # about 115 kPa: over ArduSub's FS_PRESS_MAX of 105 kPa too


def test_a_step_overheat_ends_with_its_duration():
    p = player([EnclosureOverheat(1.0, rise=50.0, duration=4.0)])
    p.update(1.0)
    assert p.enclosure.temperature_c == AMBIENT_C + 50.0
    p.update(5.0)
    assert p.enclosure.temperature_c == AMBIENT_C


def roundtrip(msg):
    sender, receiver = mavlink.MAVLink(None, 1, mavlink.MAV_COMP_ID_USER1), mavlink.MAVLink(None)
    (back,) = receiver.parse_buffer(msg.pack(sender))
    return back


def test_the_internal_barometer_and_the_leak_detector_cross_the_link_as_mavlink():
    baro = roundtrip(wire.encode_baro(12.5, 113_500.0, 61.25))
    assert baro.get_type() == "SCALED_PRESSURE" and baro.time_boot_ms == 12_500
    pressure, temperature = wire.decode_baro(baro)
    assert pressure == pytest.approx(113_500.0, rel=1e-6) and temperature == 61.25
    for wet in (True, False):
        status = roundtrip(wire.encode_leak(wet))
        assert status.onboard_control_sensors_present == mavlink.MAV_SYS_STATUS_EXTENSION_USED
        assert status.onboard_control_sensors_enabled_extended == mavlink.MAV_SYS_STATUS_SENSOR_LEAK
        assert wire.decode_leak(status) is wet
    no_detector = mavlink.MAVLink_sys_status_message(0, 0, 0, 0, 0, -1, -1, 0, 0, 0, 0, 0, 0)
    assert wire.decode_leak(roundtrip(no_detector)) is None


def test_scenario_files_give_leaks_and_overheats_and_refuse_bad_ones():
    s = parse_scenario(
        '[[event]]\nat = 5.0\ntype = "leak"\nduration = 10.0\n'
        '[[event]]\nat = 6.0\ntype = "enclosure-overheat"\nrise = 40.0\nramp = 30.0\n'
        '[[event]]\nat = 7.0\ntype = "leak"\n'
    )
    assert s.events == (Leak(5.0, 10.0), EnclosureOverheat(6.0, 40.0, 30.0), Leak(7.0))
    for bad, what in (
        ('type = "enclosure-overheat"\n', "rise.*missing"),
        ('type = "enclosure-overheat"\nrise = -1.0\n', "rise.*above 0"),
        ('type = "enclosure-overheat"\nrise = 10.0\nramp = -2.0\n', "ramp.*at least 0"),
        ('type = "leak"\nduration = 0.0\n', "duration.*above 0"),
        ('type = "leak"\nwet = true\n', "wet.*not a field"),
    ):
        with pytest.raises(ScenarioError, match=what):
            parse_scenario(f"[[event]]\nat = 1.0\n{bad}")
