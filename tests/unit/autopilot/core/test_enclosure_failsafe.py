"""The enclosure's failsafes as ArduSub's failsafe.cpp has them: the leak (FS_LEAK_ENABLE 0, 1,
2; the detector's 3 s cooldown; "Leak Detected" every 20 s), the internal pressure and
temperature (FS_*_ENABLE 0, 1; 2 s over the limit, "... critical!" every 30 s, the first 30 s
after the last good reading); parameters set through the real parameter service, readings
stamped with simulation time."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.enclosure_failsafe import LEAK_TEXT
from autopilot.mavlink.onboard import Onboard
from auvlink.mavlink.modes import Mode
from auvlink.vehicle import load_vehicle

STEP = 0.25
"""The simulator's enclosure period."""


def vehicle(**params: float) -> Onboard:
    v = Onboard.build(load_vehicle("auv"))
    for name, value in params.items():
        v.params.set(name, value)
    return v


def armed_in_poshold(v: Onboard) -> None:
    v.failsafes.fix_received(0.0)
    v.commander.observe((0.0, 0.0, 20.0, 0.0))
    v.commander.set_mode(Mode.POSHOLD)
    assert v.commander.arm().accepted


def run_leak(v: Onboard, start: float, end: float, wet) -> list:
    """Readings every STEP from ``start`` to ``end`` (wet(t) says the probe's state), each
    checked and reacted to as the process does; the changes that came of them, with times."""
    out = []
    t = start
    while t < end - 1e-9:
        v.failsafes.leak_received(t, wet(t))
        for change in v.failsafes.check(0.0, v.commander.armed, 0.0):
            v.commander.failsafe(change)
            out.append((t, change))
        t += STEP
    return out


def run_baro(v: Onboard, start: float, end: float, pressure, temperature) -> list:
    out = []
    t = start
    while t < end - 1e-9:
        v.failsafes.baro_received(t, pressure(t), temperature(t))
        out += [(t, c) for c in v.failsafes.check(0.0, v.commander.armed, 0.0)]
        t += STEP
    return out


def leak_texts(changes) -> list[tuple[float, str, int]]:
    return [(t, c.text, c.severity) for t, c in changes if c.kind == "leak"]


def test_a_leak_warns_at_once_and_every_20_s_at_critical_and_clears_3_s_after_dry():
    v = vehicle()
    assert v.failsafes.enclosure.leak.action == 1  # ArduSub's default: warn only
    armed_in_poshold(v)
    changes = run_leak(v, 0.0, 60.0, lambda t: 10.0 <= t < 50.0)
    texts = leak_texts(changes)
    assert [t for t, _, _ in texts] == [10.0, 30.0, 50.0]  # wet until 53 s by the cooldown
    assert {(text, sev) for _, text, sev in texts} == {(LEAK_TEXT, mavlink.MAV_SEVERITY_CRITICAL)}
    assert [c.tripped for _, c in changes] == [True, False, False]  # one trip, then repeats
    assert v.commander.mode is Mode.POSHOLD  # warn only
    assert not v.failsafes.enclosure.leak.detected and not v.failsafes.in_force  # dry at 53 s
    assert v.failsafes.state == "none"


def test_the_detector_stays_wet_3_s_after_its_last_wet_reading():
    v = vehicle()
    run_leak(v, 0.0, 1.0, lambda t: True)
    run_leak(v, 1.0, 3.75, lambda t: False)
    assert v.failsafes.enclosure.leak.detected and v.failsafes.in_force
    assert v.failsafes.state == "leak"
    run_leak(v, 3.75, 4.25, lambda t: False)  # 3.75 s > 0.75 s + 3 s
    assert not v.failsafes.enclosure.leak.detected


def test_fs_leak_enable_2_surfaces_an_armed_vehicle_once():
    v = vehicle(FS_LEAK_ENABLE=2)
    armed_in_poshold(v)
    run_leak(v, 0.0, 5.0, lambda t: t >= 2.0)
    assert v.commander.mode is Mode.SURFACE
    v.commander.set_mode(Mode.POSHOLD)  # the pilot takes over, as ArduSub lets them
    run_leak(v, 5.0, 30.0, lambda t: True)
    assert v.commander.mode is Mode.POSHOLD  # the action is taken once per leak
    run_leak(v, 30.0, 40.0, lambda t: False)
    run_leak(v, 40.0, 41.0, lambda t: True)  # a new leak acts again
    assert v.commander.mode is Mode.SURFACE


def test_fs_leak_enable_2_leaves_a_disarmed_vehicle_alone():
    v = vehicle(FS_LEAK_ENABLE=2)
    texts = leak_texts(run_leak(v, 0.0, 2.0, lambda t: True))
    assert [text for _, text, _ in texts] == [LEAK_TEXT]
    assert v.commander.mode is Mode.MANUAL and not v.commander.armed


def test_fs_leak_enable_0_says_nothing_and_holds_nothing():
    v = vehicle(FS_LEAK_ENABLE=0)
    armed_in_poshold(v)
    assert run_leak(v, 0.0, 30.0, lambda t: True) == []
    assert not v.failsafes.in_force and v.commander.mode is Mode.POSHOLD


def test_leak1_pin_and_logic_are_fixed_and_refused_out_loud():
    v = vehicle()
    gcs, onboard = mavlink.MAVLink(None, 255, 190), mavlink.MAVLink(None, 1, 1)
    for name, value in (("LEAK1_PIN", 27), ("LEAK1_LOGIC", 1), ("FS_LEAK_ENABLE", 3)):
        msg = mavlink.MAVLink_param_set_message(
            1, 1, name.encode(), value, mavlink.MAV_PARAM_TYPE_INT32
        )
        answers = v.params.handle(onboard.parse_buffer(msg.pack(gcs))[0], 0.0)
        assert [m.get_type() for m in answers] == ["STATUSTEXT", "PARAM_VALUE"], name
        assert answers[0].text.startswith(f"Refused {name}")
        assert answers[1].param_value == v.params.get(name) != value
    assert (v.params.get("LEAK1_PIN"), v.params.get("LEAK1_LOGIC")) == (-1, 0)


ATMOSPHERE = 101_325.0


def test_internal_pressure_over_fs_press_max_warns_after_30_s_and_every_30_s():
    v = vehicle(FS_PRESS_ENABLE=1)
    changes = run_baro(v, 0.0, 100.0, lambda t: 106_000.0 if t >= 10.0 else ATMOSPHERE,
                       lambda t: 25.0)  # fmt: skip
    assert [(t, c.text, c.severity) for t, c in changes] == [
        (40.0, "Internal pressure critical!", mavlink.MAV_SEVERITY_WARNING),
        (70.25, "Internal pressure critical!", mavlink.MAV_SEVERITY_WARNING),
    ]  # the last good reading at 9.75 s: warned when more than 30 s later, then again
    assert v.failsafes.enclosure.pressure.tripped and v.failsafes.in_force


def test_the_internal_failsafe_is_in_force_after_2_s_over_and_one_good_reading_clears_it():
    v = vehicle(FS_TEMP_ENABLE=1, FS_TEMP_MAX=50)
    watch = v.failsafes.enclosure.temperature
    run_baro(v, 0.0, 2.25, lambda t: ATMOSPHERE, lambda t: 55.0)
    assert not watch.tripped  # 2 s, not more
    run_baro(v, 2.25, 2.5, lambda t: ATMOSPHERE, lambda t: 55.0)
    assert watch.tripped and v.failsafes.state == "temperature"
    run_baro(v, 2.5, 2.75, lambda t: ATMOSPHERE, lambda t: 49.0)
    assert not watch.tripped and not v.failsafes.in_force
    changes = run_baro(v, 2.75, 40.0, lambda t: ATMOSPHERE, lambda t: 50.0)  # at the limit
    assert [c.text for _, c in changes] == ["Internal temperature critical!"]


@pytest.mark.parametrize("name", ["PRESS", "TEMP"])
def test_fs_press_and_temp_enable_0_is_ardusubs_default_and_says_nothing(name):
    v = vehicle()
    assert v.params.get(f"FS_{name}_ENABLE") == 0
    assert (v.params.get("FS_PRESS_MAX"), v.params.get("FS_TEMP_MAX")) == (105_000, 62)
    assert run_baro(v, 0.0, 100.0, lambda t: 2e5, lambda t: 90.0) == []
    assert not v.failsafes.in_force


def test_disabling_clears_an_internal_failsafe_in_force():
    v = vehicle(FS_PRESS_ENABLE=1)
    run_baro(v, 0.0, 5.0, lambda t: 2e5, lambda t: 25.0)
    assert v.failsafes.in_force
    v.params.set("FS_PRESS_ENABLE", 0)
    run_baro(v, 5.0, 5.25, lambda t: 2e5, lambda t: 25.0)
    assert not v.failsafes.in_force


def test_the_internal_failsafes_only_warn():
    v = vehicle(FS_PRESS_ENABLE=1, FS_TEMP_ENABLE=1)
    armed_in_poshold(v)
    for _, change in run_baro(v, 0.0, 70.0, lambda t: 2e5, lambda t: 90.0):
        v.commander.failsafe(change)
    assert v.commander.armed and v.commander.mode is Mode.POSHOLD
