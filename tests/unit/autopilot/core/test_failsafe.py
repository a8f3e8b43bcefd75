"""The low-battery failsafe (AP_BattMonitor's, as ArduSub uses it) and the commander's reaction:
thresholds on voltage (held for BATT_LOW_TIMER) and capacity, trips once per level, only while
armed, actions by priority; parameters through the real parameter service."""

from __future__ import annotations

from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Commander
from autopilot.core.failsafe import BatteryAction, BatteryLevel, Failsafes
from autopilot.core.mission import MissionLimits
from autopilot.core.parameters import apply_parameter
from autopilot.mavlink.onboard import Onboard
from auvlink.mavlink.modes import Mode
from auvlink.records import BatteryReading
from auvlink.vehicle import load_vehicle

SPEC = load_vehicle("auv").battery
FULL = BatteryReading(0.0, 54.0, 5.0, 0.0, 0.0, 100)


def reading(t: float, voltage: float = 50.0, used_mah: float = 0.0) -> BatteryReading:
    return replace(FULL, t=t, voltage=voltage, consumed_mah=used_mah)


def feed(fs: Failsafes, readings, armed: bool = True) -> list:
    """Each reading, then a check, as the process does: every change that came of them."""
    changes = []
    for r in readings:
        fs.battery_received(r)
        changes += [c for c in fs.check(0.0, armed) if c.kind == "battery"]
    return changes


def test_the_defaults_are_set_for_the_vehicles_pack_and_off_without_one():
    fs = Failsafes(battery=SPEC)
    b = fs.battery
    assert b.low_mah == pytest.approx(0.2 * SPEC.capacity_mah)
    assert b.critical_mah == pytest.approx(0.1 * SPEC.capacity_mah)
    assert SPEC.empty_voltage < b.critical_voltage < b.low_voltage < SPEC.nominal_voltage
    assert (b.low_action, b.critical_action) == (BatteryAction.WARN, BatteryAction.SURFACE)
    none = Failsafes().battery
    assert none.low_mah == none.low_voltage == none.critical_mah == none.critical_voltage == 0
    assert not feed(Failsafes(), [reading(t, voltage=1.0, used_mah=1e9) for t in range(30)])


def test_low_capacity_trips_once_with_ardupilots_text():
    fs = Failsafes(battery=SPEC)
    left_15_percent = 0.85 * SPEC.capacity_mah
    changes = feed(fs, [reading(t, 47.0, left_15_percent + t) for t in range(5)])
    assert len(changes) == 1 and changes[0].tripped
    assert changes[0].text == f"Battery 1 is low 47.00V used {left_15_percent:.0f} mAh"
    assert fs.battery.level is BatteryLevel.LOW and fs.in_force
    assert fs.state == "battery-low"


def test_a_low_voltage_counts_only_once_it_has_lasted_batt_low_timer():
    fs = Failsafes(battery=SPEC)
    low = fs.battery.low_voltage - 0.5
    # a hard manoeuvre sags the voltage for 9 s, then it recovers: nothing
    assert not feed(fs, [reading(t, low) for t in range(10)] + [reading(10.0, 50.0)])
    # below again, now for longer than the 10 s timer (the readings' own clock)
    changes = feed(fs, [reading(20.0 + t, low) for t in range(12)])
    assert len(changes) == 1 and "is low" in changes[0].text
    assert fs.battery.level is BatteryLevel.LOW


def test_timer_zero_means_a_voltage_never_trips():
    fs = Failsafes(battery=SPEC)
    apply_parameter(fs.battery, "BATT_LOW_TIMER", 0)
    assert not feed(fs, [reading(t, 1.0) for t in range(200)])


def test_nothing_trips_while_disarmed():
    fs = Failsafes(battery=SPEC)
    assert not feed(fs, [reading(t, 30.0, 59_000.0) for t in range(20)], armed=False)
    assert fs.battery.level is BatteryLevel.NONE
    assert feed(fs, [reading(30.0, 30.0, 59_000.0)])  # armed: critical at once (capacity)


def test_critical_follows_low_and_an_unknown_charge_never_trips():
    fs = Failsafes(battery=SPEC)
    assert not feed(fs, [replace(reading(t, 50.0), consumed_mah=float("nan")) for t in range(5)])
    low = feed(fs, [reading(10.0, 48.0, 50_000.0)])
    critical = feed(fs, [reading(11.0, 47.0, 55_000.0), reading(12.0, 46.0, 56_000.0)])
    assert ["is low" in c.text for c in low] == [True]
    assert ["is critical" in c.text for c in critical] == [True]
    assert fs.battery.level is BatteryLevel.CRITICAL and fs.battery_action is BatteryAction.SURFACE


def commander(low: int, critical: int) -> tuple[Commander, Failsafes]:
    fs = Failsafes(battery=SPEC)
    apply_parameter(fs.battery, "BATT_FS_LOW_ACT", low)
    apply_parameter(fs.battery, "BATT_FS_CRT_ACT", critical)
    c = Commander(MissionLimits(), fs)
    fs.fix_received(0.0)
    c.observe((0.0, 0.0, 20.0, 0.0))
    c.set_mode(Mode.POSHOLD)
    assert c.arm().accepted
    return c, fs


def react(c: Commander, fs: Failsafes, used_mah: float) -> None:
    for change in feed(fs, [reading(1.0, 47.0, used_mah)]):
        c.failsafe(change)


@pytest.mark.parametrize(
    ("action", "armed", "mode"),
    [(BatteryAction.NONE, True, Mode.POSHOLD), (BatteryAction.WARN, True, Mode.POSHOLD),
     (BatteryAction.DISARM, False, Mode.POSHOLD), (BatteryAction.SURFACE, True, Mode.SURFACE)],
)  # fmt: skip
def test_the_low_battery_failsafe_acts_as_configured(action, armed, mode):
    c, fs = commander(low=action, critical=BatteryAction.NONE)
    react(c, fs, 0.85 * SPEC.capacity_mah)
    assert (c.armed, c.mode) == (armed, mode)


def test_surfacing_flies_up_and_a_lower_ranked_critical_action_does_not_undo_it():
    c, fs = commander(low=BatteryAction.SURFACE, critical=BatteryAction.WARN)
    react(c, fs, 0.85 * SPEC.capacity_mah)
    assert c.mode is Mode.SURFACE
    c.set_mode(Mode.POSHOLD)  # the pilot takes over, as ArduSub lets them
    react(c, fs, 0.95 * SPEC.capacity_mah)
    assert fs.battery.level is BatteryLevel.CRITICAL
    assert fs.battery_action is BatteryAction.NONE  # 'warn' ranks below 'surface'
    assert c.mode is Mode.POSHOLD


def test_a_higher_ranked_critical_action_acts_after_a_low_warning():
    c, fs = commander(low=BatteryAction.WARN, critical=BatteryAction.DISARM)
    react(c, fs, 0.85 * SPEC.capacity_mah)
    assert c.armed
    react(c, fs, 0.95 * SPEC.capacity_mah)
    assert not c.armed


def test_the_battery_parameters_travel_the_parameter_protocol_and_bad_values_are_refused():
    v = Onboard.build(load_vehicle("auv"))
    gcs, vehicle = mavlink.MAVLink(None, 255, 190), mavlink.MAVLink(None, 1, 1)

    def ask(name, value, kind=mavlink.MAV_PARAM_TYPE_REAL32):
        msg = mavlink.MAVLink_param_set_message(1, 1, name.encode(), value, kind)
        return [m.get_type() for m in v.params.handle(vehicle.parse_buffer(msg.pack(gcs))[0], 0)]

    assert "STATUSTEXT" not in ask("BATT_FS_LOW_ACT", 2, mavlink.MAV_PARAM_TYPE_INT32)
    assert v.failsafes.battery.low_action is BatteryAction.DISARM
    assert "STATUSTEXT" in ask("BATT_FS_CRT_ACT", 4, mavlink.MAV_PARAM_TYPE_INT32)
    assert "STATUSTEXT" in ask("BATT_LOW_VOLT", float("nan"))
    assert "STATUSTEXT" in ask("BATT_LOW_TIMER", 1e6, mavlink.MAV_PARAM_TYPE_INT32)
    assert v.failsafes.battery.critical_action is BatteryAction.SURFACE
    assert v.failsafes.battery.timer == 10


def test_arming_is_refused_on_a_battery_below_a_threshold_unless_forced():
    fs = Failsafes(battery=SPEC)
    c = Commander(MissionLimits(), fs)
    fs.fix_received(0.0)
    c.observe((0.0, 0.0, 20.0, 0.0))
    fs.battery_received(reading(1.0, fs.battery.low_voltage - 0.1))
    refused = c.arm()
    assert not refused.accepted and not c.armed
    assert refused.text == "Arming refused: Battery 1 low voltage failsafe"
    fs.battery_received(reading(2.0, 50.0, SPEC.capacity_mah - fs.battery.critical_mah + 1.0))
    assert c.arm().text == "Arming refused: Battery 1 critical capacity failsafe"
    assert c.arm(force=True).accepted  # 21196 skips the pre-arm checks, as ArduPilot's does
    c.disarm()
    fs.battery_received(reading(3.0))  # a fresh pack
    assert c.arm().accepted


def test_batt_monitor_is_the_smart_batterys_type_or_0_which_turns_the_monitor_off():
    v = Onboard.build(load_vehicle("auv"))
    assert (v.params.get("BATT_MONITOR"), v.params.get("BATT_CAPACITY")) == (7, 60_000)
    for other in (3, 4, 5):
        with pytest.raises(ValueError, match="smart battery"):
            v.params.set("BATT_MONITOR", other)
    assert v.failsafes.battery.enabled
    drained = reading(1.0, 40.0, 0.95 * SPEC.capacity_mah)
    v.params.set("BATT_MONITOR", 0)
    assert not feed(v.failsafes, [drained]) and v.failsafes.battery.arming_problem() is None
    v.params.set("BATT_MONITOR", 7)
    assert [c.tripped for c in feed(v.failsafes, [drained])] == [True]


def test_a_vehicle_without_a_battery_has_no_monitor_to_turn_on():
    v = Onboard.build(replace(load_vehicle("auv"), battery=None))
    assert (v.params.get("BATT_MONITOR"), v.params.get("BATT_CAPACITY")) == (0, 0)
    with pytest.raises(ValueError, match="out of range"):
        v.params.set("BATT_MONITOR", 7)


def test_batt_capacity_is_what_the_mah_thresholds_count_from_and_0_is_unknown():
    v = Onboard.build(load_vehicle("auv"))
    half = reading(1.0, 50.0, 30_000.0)
    v.params.set("BATT_CAPACITY", 35_000)  # a smaller pack: 5000 mAh left, below BATT_CRT_MAH
    assert [c.text for c in feed(v.failsafes, [half])] == [
        "Battery 1 is critical 50.00V used 30000 mAh"
    ]
    w = Onboard.build(load_vehicle("auv"))
    w.params.set("BATT_CAPACITY", 0)
    assert not feed(w.failsafes, [reading(1.0, 50.0, 1e6)])
