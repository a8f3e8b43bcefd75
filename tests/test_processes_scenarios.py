"""Scenarios on the real processes: a navigation dropout trips the failsafe, a lossy link
does not stop a mission."""

import subprocess

from tests.test_processes_mission import groundstation, survey_with_helix
from tools.stack import BIN

POSHOLD = 16


def test_a_dropout_longer_than_the_timeout_trips_the_failsafe_in_lockstep(stack, tmp_path):
    scenario = tmp_path / "dropout.toml"
    scenario.write_text(
        'name = "dropout"\n[[event]]\nat = 3.0\ntype = "nav-dropout"\nduration = 4.0\n'
    )
    sim = stack.sitl("--lockstep", "--scenario", str(scenario))
    stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(POSHOLD).result == 0
    assert stack.arm().result == 0
    lost = stack.recv("STATUSTEXT", 20.0, lambda m: "navigation fix lost" in m.text)
    assert lost is not None
    back = stack.recv("STATUSTEXT", 20.0, lambda m: "Navigation fix back" in m.text)
    assert back is not None
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.system_status == 5  # MAV_STATE_CRITICAL: latched until the pilot acts
    assert stack.set_mode(POSHOLD).result == 0
    assert stack.recv("HEARTBEAT", 5.0, lambda m: m.system_status == 4) is not None  # ACTIVE
    sim.stop()
    assert "dropped 400" in sim.output()  # 4 s at 100 Hz


def test_a_mission_completes_over_a_lossy_simulator_link(stack, tmp_path):
    sim = stack.sitl("--lockstep", "--scenario", "lossy-link")
    stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    flown = groundstation(stack, "run", str(mission))
    assert flown.returncode == 0, flown.stderr[-2000:]
    sim.stop()
    resends = int(sim.output().split("resends ")[1].split(",")[0])
    assert resends > 100  # the loss was real, and lockstep rode through it


def test_a_scenario_file_with_a_mistake_is_refused_naming_the_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n\n[[event]]\nat = 1.0\ntype = "current"\nnorht = 0.3\n')
    run = subprocess.run(
        [str(BIN / "sitl"), "--scenario", str(bad)], capture_output=True, text=True, timeout=30
    )
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1  # one clear line
    assert f"{bad}:6" in run.stderr and "norht" in run.stderr
