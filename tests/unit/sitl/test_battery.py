"""The simulated battery: draw from thrust, sag under load, cut-off when empty, readings, and
the scenario events that drain or fault it, in the simulator as the process runs it."""

import math
import random
from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import common as mavlink

from auvlink.mavlink import battery_status
from auvlink.mavlink.simlink import BATTERY_PERIOD_S
from auvlink.vehicle import load_vehicle
from sitl.battery import Battery
from sitl.dynamics import VehicleModel
from sitl.events import BatteryDrain, BatteryFault, EventPlayer
from sitl.main import Simulator
from sitl.scenario import ScenarioError, parse_scenario
from sitl.sensors import NavSensor

AUV = load_vehicle("auv")
SPEC = AUV.battery
LIMITS = [t.max_thrust for t in AUV.thrusters]
ONES = [1.0] * len(LIMITS)


def _battery() -> Battery:
    return Battery(SPEC, LIMITS)


def _hours_to_empty(thrust_fraction: float) -> float:
    b = _battery()
    b.load([thrust_fraction * m for m in LIMITS], ONES)
    hours = 0.0
    while not b.depleted:
        b.advance(5.0)
        hours += 5.0 / 3600.0
    return hours


def test_the_battery_drains_faster_at_full_thrust():
    idle, cruise, full = _hours_to_empty(0.0), _hours_to_empty(0.3), _hours_to_empty(1.0)
    assert idle > cruise > full
    # hotel load alone: capacity / hotel current; all eight at full: about ten minutes
    assert idle == pytest.approx(SPEC.capacity / SPEC.hotel_current, rel=0.01)
    full_current = SPEC.hotel_current + 8 * SPEC.thruster_current
    assert full == pytest.approx(SPEC.capacity / full_current, rel=0.02)


def test_current_grows_as_thrust_to_the_three_halves_and_either_direction_draws():
    b = _battery()
    b.load([0.25 * LIMITS[0]] + [0.0] * 7, ONES)
    quarter = b.current - SPEC.hotel_current
    b.load([-1.0 * LIMITS[0]] + [0.0] * 7, ONES)
    full = b.current - SPEC.hotel_current
    assert full == pytest.approx(SPEC.thruster_current)
    assert quarter == pytest.approx(full * 0.25**1.5)


def test_voltage_sags_under_load_and_falls_with_the_charge():
    b = _battery()
    rest = b.voltage
    assert rest == pytest.approx(SPEC.full_voltage - SPEC.hotel_current * SPEC.internal_resistance)
    b.load(LIMITS, ONES)
    assert rest - b.voltage == pytest.approx(8 * SPEC.thruster_current * SPEC.internal_resistance)
    loaded = b.voltage
    b.advance(120.0)
    assert b.voltage < loaded and b.charge < 1.0


def test_charge_and_energy_are_the_integrals_of_current_and_power():
    b = _battery()
    b.load([0.5 * m for m in LIMITS], ONES)
    amps, volts = b.current, b.voltage
    b.advance(1.0)
    assert b.used_ah == pytest.approx(amps / 3600.0)
    assert b.energy_j == pytest.approx(amps * volts)


def test_a_failed_thruster_draws_nothing_and_a_command_beyond_the_limit_no_more():
    b = _battery()
    b.load([2.0 * LIMITS[0], LIMITS[1]] + [0.0] * 6, [1.0, 0.0] + [1.0] * 6)
    assert b.current == pytest.approx(SPEC.hotel_current + SPEC.thruster_current)


def test_an_empty_pack_is_cut_off_and_says_so():
    b = _battery()
    b.set_charge(0.0)
    b.load(LIMITS, ONES)
    assert b.depleted and b.current == 0.0
    r = b.reading(3.0)
    assert r.remaining == 0
    assert r.charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_FAILED
    assert r.faults & mavlink.MAV_BATTERY_FAULT_DEEP_DISCHARGE


def test_a_reading_survives_the_battery_status_encoding():
    b = _battery()
    b.load([0.4 * m for m in LIMITS], ONES)
    b.advance(600.0)
    r = b.reading(600.0)
    mav = mavlink.MAVLink(None, 1, 191)
    wire = mav.decode(bytearray(battery_status.encode(r, r.charge_state).pack(mav)))
    back = battery_status.decode(wire, 600.0)
    assert back.voltage == pytest.approx(r.voltage, abs=0.001)
    assert back.current == pytest.approx(r.current, abs=0.01)
    assert back.consumed_mah == pytest.approx(r.consumed_mah, abs=0.5)
    assert back.remaining == r.remaining == round(b.charge * 100)
    assert back.charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_OK


def test_the_drain_and_fault_events_reach_the_battery():
    b = _battery()
    events = [BatteryDrain(1.0, 0.15), BatteryFault(2.0, voltage_drop=3.0, duration=1.0)]
    model = VehicleModel(AUV)
    player = EventPlayer(events, model, NavSensor(0), random.Random(0), battery=b)
    player.update(1.0)
    assert b.charge == pytest.approx(0.15)
    before = b.voltage
    player.update(2.0)
    assert before - b.voltage == pytest.approx(3.0)
    r = b.reading(2.0)
    assert r.charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_UNHEALTHY
    assert r.faults & mavlink.MAV_BATTERY_FAULT_CELL_FAIL
    player.update(3.0)
    assert b.voltage == pytest.approx(before)


def test_battery_events_need_a_battery():
    model = VehicleModel(AUV)
    with pytest.raises(ValueError, match="battery"):
        EventPlayer([BatteryDrain(0.0, 0.5)], model, NavSensor(0), random.Random(0))


SCENARIO = """
[[event]]
at = 1.0
type = "battery-drain"
remaining = {remaining}
"""


def test_a_scenario_refuses_a_bad_drain_and_a_vehicle_without_battery():
    assert parse_scenario(SCENARIO.format(remaining=0.2), vehicle=AUV).events
    with pytest.raises(ScenarioError, match=r"<string>:5: event 1 \(battery-drain\), field "):
        parse_scenario(SCENARIO.format(remaining=1.5), vehicle=AUV)
    with pytest.raises(ScenarioError, match="has no \\[battery\\]"):
        parse_scenario(SCENARIO.format(remaining=0.2), vehicle=replace(AUV, battery=None))
    fault = '[[event]]\nat = 0.0\ntype = "battery-fault"\n'
    with pytest.raises(ScenarioError, match="voltage_drop or extra_current"):
        parse_scenario(fault, vehicle=AUV)
    with pytest.raises(ScenarioError, match="at most 1000"):
        parse_scenario(fault + "voltage_drop = 5000.0\n", vehicle=AUV)


class _Wire:
    """A link that keeps what the simulator sends instead of sending it."""

    def __init__(self) -> None:
        self.sent: list = []
        self.sock = None

    def send(self, msg) -> None:
        self.sent.append(msg)


def test_the_simulator_sends_battery_status_at_its_period_of_simulation_time():
    wire = _Wire()
    sim = Simulator(AUV, wire, 100.0, lockstep=True, speedup=1.0, seed=0)
    for _ in range(int(5.0 / sim.period) + 1):  # five seconds of simulation, sample by sample
        sim._send_sample()
        sim.model.advance(sim.period)
        sim.battery.advance(sim.period)
    readings = [m for m in wire.sent if m.get_type() == "BATTERY_STATUS"]
    assert len(readings) == round(5.0 / BATTERY_PERIOD_S) + 1
    assert all(not math.isnan(battery_status.decode(m, 0.0).voltage) for m in readings)
    assert battery_status.decode(readings[-1], 0.0).consumed_mah > 0.0  # the hotel load drew
