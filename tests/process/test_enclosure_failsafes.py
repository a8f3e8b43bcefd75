"""The enclosure's failsafes on the real processes: the simulator's leak detector reports over
the simulator link, and the autopilot acts as ArduSub does."""

from pymavlink import mavutil

from auvlink.mavlink.modes import Mode
from tests.support.gcs import param_set

M = mavutil.mavlink


def test_a_scenario_leak_under_fs_leak_enable_2_surfaces_the_vehicle_with_leak_detected(
    stack, tmp_path
):
    scenario = tmp_path / "leak.toml"
    scenario.write_text('name = "leak"\n[[event]]\nat = 2.0\ntype = "leak"\n')
    stack.sitl("--lockstep", "--scenario", str(scenario))
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert param_set(stack, "FS_LEAK_ENABLE", 2).param_value == 2
    assert stack.set_mode(Mode.POSHOLD).result == 0
    assert stack.arm().result == 0
    leak = stack.recv("STATUSTEXT", 30.0, lambda m: m.text == "Leak Detected")
    assert leak is not None and leak.severity == M.MAV_SEVERITY_CRITICAL
    surfacing = stack.recv(
        "HEARTBEAT",
        10.0,
        lambda m: m.custom_mode == Mode.SURFACE and m.system_status == M.MAV_STATE_CRITICAL,
    )
    assert surfacing is not None and surfacing.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert ap.alive()


def test_a_leak_under_the_default_fs_leak_enable_only_warns(stack, tmp_path):
    scenario = tmp_path / "leak.toml"
    scenario.write_text('name = "leak"\n[[event]]\nat = 1.0\ntype = "leak"\nduration = 2.0\n')
    stack.sitl("--lockstep", "--scenario", str(scenario))
    stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(Mode.POSHOLD).result == 0
    assert stack.arm().result == 0
    assert stack.recv("STATUSTEXT", 30.0, lambda m: m.text == "Leak Detected") is not None
    dry = stack.recv("HEARTBEAT", 30.0, lambda m: m.system_status == M.MAV_STATE_ACTIVE)
    assert dry is not None and dry.custom_mode == Mode.POSHOLD  # 3 s after the leak stopped


def test_an_enclosure_overheat_warns_internal_temperature_critical_with_fs_temp_enable_1(
    stack, tmp_path
):
    """The simulator's internal barometer carries the heat (SCALED_PRESSURE); the warning comes
    30 s of simulation time after the last reading under FS_TEMP_MAX, as ArduSub's."""
    scenario = tmp_path / "hot.toml"
    scenario.write_text(
        'name = "hot"\ntime_base = "simulation"\n'
        '[[event]]\nat = 1.0\ntype = "enclosure-overheat"\nrise = 50.0\n'
    )
    stack.sitl("--lockstep", "--scenario", str(scenario))
    stack.autopilot()
    stack.wait_heartbeat()
    assert param_set(stack, "FS_TEMP_ENABLE", 1).param_value == 1
    hot = stack.recv("STATUSTEXT", 60.0, lambda m: m.text == "Internal temperature critical!")
    assert hot is not None and hot.severity == M.MAV_SEVERITY_WARNING
    critical = stack.recv("HEARTBEAT", 5.0, lambda m: m.system_status == M.MAV_STATE_CRITICAL)
    assert critical is not None
    status = stack.recv("SYS_STATUS", 5.0)  # no enclosure bits toward ground stations
    assert status is not None and status.onboard_control_sensors_present_extended == 0
