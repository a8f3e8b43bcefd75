"""Scenarios on the real processes: a navigation dropout trips the failsafe, a lossy link
does not stop a mission, a thruster that dies mid-mission is found and flown without."""

import numpy as np
import pytest
from pymavlink import mavutil

from auvlink.mavlink.modes import Mode
from tests.support.gcs import fly_until, start_recorder
from tests.support.missions import by_time, plan, read_topics, survey_with_helix
from tests.support.processes import groundstation, run
from tests.support.text import number

M = mavutil.mavlink
FS_NAV_TIMEOUT = 1.0
"""The parameter's default, in seconds of simulation time in lockstep."""


def test_a_dropout_longer_than_the_timeout_trips_the_failsafe_in_lockstep(stack, tmp_path):
    """The dropout starts 3 s after arming; the failsafe trips FS_NAV_TIMEOUT later, counted on
    the simulation clock of the bus records (the run is many times faster than real time)."""
    scenario = tmp_path / "dropout.toml"
    scenario.write_text(
        'name = "dropout"\n[[event]]\nat = 3.0\ntype = "nav-dropout"\nduration = 4.0\n'
    )
    log = tmp_path / "dropout.mcap"
    recorder = start_recorder(stack, log)
    sim = stack.sitl("--lockstep", "--scenario", str(scenario))
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(Mode.POSHOLD).result == 0
    assert stack.arm().result == 0
    lost = stack.recv("STATUSTEXT", 20.0, lambda m: "navigation fix lost" in m.text)
    assert lost is not None
    back = stack.recv("STATUSTEXT", 20.0, lambda m: "Navigation fix back" in m.text)
    assert back is not None
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.system_status == M.MAV_STATE_CRITICAL  # latched until the pilot acts
    assert stack.set_mode(Mode.POSHOLD).result == 0
    active = stack.recv("HEARTBEAT", 5.0, lambda m: m.system_status == M.MAV_STATE_ACTIVE)
    assert active is not None
    assert (ap.stop(), sim.stop(), recorder.stop()) == (0, 0, 0)
    assert number(sim.output(), "dropped") == 400  # 4 s at 100 Hz
    status = read_topics(log)["status"]
    armed_at = min(r["t"] for r in status if r["armed"])
    tripped_at = min(r["t"] for r in status if "nav" in r["failsafe"])
    assert tripped_at - armed_at == pytest.approx(3.0 + FS_NAV_TIMEOUT, abs=0.05)  # 5 ticks


def test_a_recorded_mission_cut_by_a_failsafe_has_the_failsafe_in_its_log(stack, tmp_path):
    scenario = tmp_path / "dropout.toml"
    scenario.write_text('name = "dropout"\n[[event]]\nat = 5.0\ntype = "nav-dropout"\n')
    stack.sitl("--lockstep", "--scenario", str(scenario))
    stack.autopilot()
    mission, log = tmp_path / "survey.plan", tmp_path / "cut.mcap"
    survey_with_helix(mission)
    flown = groundstation(
        stack, "run", str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh
    )
    assert flown.returncode == 2 and "mission interrupted" in flown.stderr
    failsafes = {r["failsafe"] for r in read_topics(log)["status"]}
    assert "nav" in failsafes, failsafes  # the log goes on past the moment it was cut


def test_a_mission_completes_over_a_lossy_simulator_link(stack, tmp_path):
    """Two legs at 1 m/s (about 20 s of simulation time, 2000 samples): with 20 % loss each
    way about a third of the exchanges are re-sent, so the count is in the hundreds; each
    re-send waits the simulator's answer timeout, which is why the legs are short and fast."""
    sim = stack.sitl("--lockstep", "--scenario", "lossy-link")
    stack.autopilot()
    mission = tmp_path / "legs.plan"
    local = M.MAV_FRAME_LOCAL_NED
    plan(
        mission,
        [
            (M.MAV_CMD_DO_CHANGE_SPEED, local, [1, 1.0, -1, 0, 0, 0, 0]),
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.5, 0, None, 6.0, 0.0, 2.0]),
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.5, 0, None, 6.0, 6.0, 3.0]),
        ],
    )
    flown = groundstation(stack, "run", str(mission))
    assert flown.returncode == 0, flown.stderr[-2000:]
    sim.stop()
    assert f"mission {mission} complete" in flown.stdout
    assert number(sim.output(), "resends") > 100  # the loss was real, and lockstep rode through it


def test_a_scenario_file_with_a_mistake_is_refused_naming_the_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n\n[[event]]\nat = 1.0\ntype = "current"\nnorht = 0.3\n')
    done = run("sitl", "--scenario", bad, timeout=60)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1  # one clear line
    assert number(done.stderr, f"{bad}:") == 6 and "norht" in done.stderr


def test_late_and_reordered_fixes_are_dropped_not_flown_on(stack, tmp_path):
    """A delayed, duplicating, reordering simulator link in real time: a fix overtaken by a
    newer one used to be flown on as fresh, and the estimate went back in time."""
    bad_link = tmp_path / "bad-link.toml"
    bad_link.write_text(
        'name = "bad-link"\ntime_base = "simulation"\n[[event]]\nat = 0.0\ntype = "link"\n'
        'delay = 0.02\nduplicate = 0.1\nreorder = 0.2\ndirection = "to-autopilot"\n'
    )
    log = tmp_path / "run.mcap"
    recorder = start_recorder(stack, log)
    sim = stack.sitl("--speedup", "4", "--scenario", str(bad_link))
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(Mode.POSHOLD).result == 0
    assert stack.arm().result == 0
    fly_until(stack, 16.0)
    assert (ap.stop(), sim.stop(), recorder.stop()) == (0, 0, 0)
    assert number(ap.output(), "late") > 20  # the link did overtake fixes
    link = sim.output().split("link to autopilot ")[1].split(";")[0]  # the simulator says so
    assert number(link, "lost") == 0 and number(link, "reordered") > 20
    estimate = read_topics(log)["nav/estimate"]
    times = [r["t"] for r in estimate]
    assert len(times) > 500 and all(b > a for a, b in zip(times, times[1:], strict=False))


def test_a_scenario_without_events_runs_but_says_so(stack, tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_text('name = "nothing"\n')
    sim = stack.sitl("--scenario", str(empty))
    stack.autopilot()
    stack.wait_heartbeat()
    assert sim.alive()
    sim.stop()
    assert f"sitl: warning: scenario {empty} has no events" in sim.output()


def test_a_thruster_failing_mid_mission_is_reported_and_flown_without(stack, tmp_path):
    """thruster-failure kills front-right 60 s after arming, on a 1 m/s leg north (about 60 N
    per horizontal thruster). Kept in the allocation, the dead thruster drags the vehicle 3.2 m
    off the path (in process); found here 2.4 s after the failure and dropped, 0.69 m at most."""
    stack.sitl("--lockstep", "--scenario", "thruster-failure")
    stack.autopilot()
    mission, log = tmp_path / "leg.plan", tmp_path / "leg.mcap"
    local = M.MAV_FRAME_LOCAL_NED
    plan(
        mission,
        [
            (M.MAV_CMD_DO_CHANGE_SPEED, local, [1, 1.0, -1, 0, 0, 0, 0]),
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 1.0, 0, None, 75.0, 0.0, 2.0]),
        ],
    )
    flown = groundstation(
        stack, "run", str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh
    )
    assert flown.returncode == 0, flown.stderr[-2000:]
    assert "thruster 1 (front-right) failed: allocation without it" in flown.stdout
    topics = read_topics(log)
    status = topics["status"]
    armed_at = min(r["t"] for r in status if r["armed"])
    failed = [r["t"] - armed_at for r in status if r["failed_thrusters"] == ["front-right"]]
    assert failed and 60.0 < failed[0] < 64.0  # found within 4 s of the failure
    truth = by_time(topics["sim/truth"], "x", "y", "z")
    tracked = [r for r in topics["control/setpoint"] if r["x"] is not None]  # null: disarmed
    setpoint = by_time(tracked, "x", "y", "z")
    common = sorted(set(truth) & set(setpoint))
    err = np.array([np.subtract(setpoint[t], truth[t]) for t in common])
    after = np.array(common) - armed_at > 60.0
    assert after.sum() > 500
    assert np.max(np.linalg.norm(err[after], axis=1)) < 1.2  # measured 0.69 m
    # a re-arm gives the thruster back, as a restart would
    assert stack.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0).result == M.MAV_RESULT_ACCEPTED
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    back = stack.recv("STATUSTEXT", 10.0, lambda m: "back in the allocation" in m.text)
    assert back is not None and "front-right" in back.text
