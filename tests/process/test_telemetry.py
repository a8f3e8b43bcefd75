"""ArduSub's telemetry through the real processes: depth as ArduSub's scripts read it
(VFR_HUD.alt, SCALED_PRESSURE2), rates set by REQUEST_DATA_STREAM (counted per second of
simulation time), and the low-battery failsafe from a scenario's drained battery."""

from __future__ import annotations

import time

import pytest
from pymavlink import mavutil

POSHOLD, SURFACE = 16, 9
DEPTH = 25.0
SURFACE_HPA = 1013.25
mav = mavutil.mavlink


def scenario(tmp_path, body: str, time_base: str = "simulation") -> str:
    path = tmp_path / "scenario.toml"
    path.write_text(f'time_base = "{time_base}"\n' + body)
    return str(path)


def param_set(stack, name: str, value: float, kind: int = mav.MAV_PARAM_TYPE_REAL32) -> None:
    gcs = stack.gcs()
    for _ in range(5):
        gcs.mav.param_set_send(stack.sysid, 1, name.encode(), value, kind)
        ack = stack.recv("PARAM_VALUE", 1.0, lambda m: m.param_id == name)
        if ack is not None and ack.param_value == pytest.approx(value, rel=1e-6):
            return
    raise AssertionError(f"{name} not set to {value}")


def after(stack, kind: str, sim_ms: int, timeout: float = 20.0):
    """The first ``kind`` stamped at or after ``sim_ms`` of simulation time."""
    msg = stack.recv(kind, timeout, lambda m: m.time_boot_ms >= sim_ms)
    assert msg is not None, f"no {kind} after {sim_ms} ms of simulation time"
    return msg


def test_depth_reads_the_same_from_vfr_hud_and_the_pressure_sensor(stack, tmp_path):
    """The vehicle, disarmed and neutrally buoyant, is moved to 25 m by the scenario and stays:
    VFR_HUD.alt is -25 m and SCALED_PRESSURE2 the pressure AP_Baro turns back into 25 m, in
    fresh water and, once BARO_SPEC_GRAV says so, in salt water."""
    moved = scenario(tmp_path, f'[[event]]\nat = 1.0\ntype = "displacement"\ndz = {DEPTH}\n')
    stack.sitl("--lockstep", "--scenario", moved)
    stack.autopilot()
    stack.wait_heartbeat()
    settled = after(stack, "LOCAL_POSITION_NED", 5_000)
    assert settled.z == pytest.approx(DEPTH, abs=0.01)
    hud = stack.recv("VFR_HUD", 10.0)
    assert hud.alt == pytest.approx(-DEPTH, abs=0.02) and hud.climb == pytest.approx(0, abs=0.01)
    for gravity in (1.0, 1.024):
        param_set(stack, "BARO_SPEC_GRAV", gravity)
        now_ms = stack.sim_time() * 1000
        pressure = after(stack, "SCALED_PRESSURE2", int(now_ms) + 100).press_abs
        assert pressure == pytest.approx(SURFACE_HPA + 98.0 * gravity * DEPTH, abs=0.05)
        assert (pressure - SURFACE_HPA) * 100 / 9800 / gravity == pytest.approx(DEPTH, abs=0.01)


def rates(stack, names: tuple[str, ...], sim_seconds: float) -> dict[str, float]:
    """Messages per second of simulation time, clocked by ATTITUDE's time stamps."""
    gcs = stack.gcs()
    counts = dict.fromkeys(names, 0)
    first = last = None
    deadline = time.time() + 60
    while time.time() < deadline:
        msg = gcs.recv_match(blocking=True, timeout=0.5)
        if msg is None:
            continue
        kind = msg.get_type()
        if kind == "ATTITUDE":
            first = msg.time_boot_ms if first is None else first
            last = msg.time_boot_ms
            if (last - first) / 1000 >= sim_seconds:
                break
        elif kind in counts and first is not None:
            counts[kind] += 1
    assert first is not None and last > first, "no ATTITUDE to count by"
    span = (last - first) / 1000
    return {k: n / span for k, n in counts.items()}


def test_request_data_stream_sets_a_groups_rate_in_simulation_time(stack):
    """At 4x real time (so that no wall-clock cap is reached): VFR_HUD at its 4 Hz, then at the
    1 Hz EXTRA2 is set to; RAW_SENSORS stopped, SCALED_PRESSURE2 stops."""
    stack.sitl("--speedup", "4")
    stack.autopilot()
    stack.wait_heartbeat()
    names = ("VFR_HUD", "SCALED_PRESSURE2")
    before = rates(stack, names, 8.0)
    assert before["VFR_HUD"] == pytest.approx(4.0, abs=0.6)
    assert before["SCALED_PRESSURE2"] == pytest.approx(2.0, abs=0.5)
    gcs = stack.gcs()
    gcs.mav.request_data_stream_send(stack.sysid, 1, mav.MAV_DATA_STREAM_EXTRA2, 1, 1)
    gcs.mav.request_data_stream_send(stack.sysid, 1, mav.MAV_DATA_STREAM_RAW_SENSORS, 5, 0)
    time.sleep(0.5)
    rates(stack, names, 1.0)  # what was already on its way
    now = rates(stack, names, 8.0)
    assert now["VFR_HUD"] == pytest.approx(1.0, abs=0.3)
    assert now["SCALED_PRESSURE2"] == 0.0
    gcs.mav.request_data_stream_send(stack.sysid, 1, mav.MAV_DATA_STREAM_ALL, 2, 1)
    time.sleep(0.5)
    rates(stack, names, 1.0)
    again = rates(stack, names, 8.0)
    assert again == pytest.approx({"VFR_HUD": 2.0, "SCALED_PRESSURE2": 2.0}, abs=0.5)


DRAINS = """
[[event]]
at = 2.0
type = "battery-drain"
remaining = 0.15

[[event]]
at = 6.0
type = "battery-drain"
remaining = 0.05
"""


@pytest.mark.parametrize(("critical_action", "surfaces"), [(3, True), (2, False)])
def test_a_drained_battery_trips_the_low_then_critical_failsafe(
    stack, tmp_path, critical_action, surfaces
):
    """The scenario leaves 15 % two seconds after arming (low: BATT_FS_LOW_ACT warns), then
    5 % (critical: BATT_FS_CRT_ACT surfaces, or disarms when set to 2); the vehicle reports it
    as ArduSub does: texts, CRITICAL heartbeat, charge state, SYS_STATUS remaining."""
    stack.sitl("--lockstep", "--scenario", scenario(tmp_path, DRAINS, time_base="armed"))
    stack.autopilot()
    stack.wait_heartbeat()
    stack.send_gcs_heartbeat()
    param_set(stack, "BATT_FS_CRT_ACT", critical_action, mav.MAV_PARAM_TYPE_INT32)
    assert stack.set_mode(POSHOLD).result == 0
    assert stack.arm().result == 0
    low = stack.recv("STATUSTEXT", 30.0, lambda m: "Battery 1 is low" in m.text)
    assert low is not None  # (warn only: lockstep outruns a look at the mode in between)
    critical = stack.recv("STATUSTEXT", 30.0, lambda m: "Battery 1 is critical" in m.text)
    assert critical is not None and " used 570" in critical.text  # 5 % of 60 Ah left
    armed = mav.MAV_MODE_FLAG_SAFETY_ARMED
    if surfaces:
        hb = stack.recv("HEARTBEAT", 5.0, lambda m: m.custom_mode == SURFACE)
        assert hb is not None and hb.base_mode & armed
    else:
        hb = stack.recv("HEARTBEAT", 5.0, lambda m: not m.base_mode & armed)
        assert hb is not None
    assert hb.system_status == mav.MAV_STATE_CRITICAL
    status = stack.recv("BATTERY_STATUS", 5.0)
    assert status.charge_state == mav.MAV_BATTERY_CHARGE_STATE_CRITICAL
    assert status.battery_remaining <= 5
    sys_status = stack.recv("SYS_STATUS", 5.0)
    assert sys_status.battery_remaining <= 5
    assert not sys_status.onboard_control_sensors_health & mav.MAV_SYS_STATUS_SENSOR_BATTERY
