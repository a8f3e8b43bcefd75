"""Missions through the whole stack: flown by `groundstation run` in lockstep and judged from
the MCAP log it records; kept across an autopilot restart."""

import json
import math
import signal

import numpy as np
import pytest

from tests.support.missions import HELIX_SEQ, by_time, read_topics, survey_with_helix
from tests.support.processes import groundstation


def test_waypoints_and_a_helix_fly_accurately_in_lockstep(stack, tmp_path):
    stack.sitl("--lockstep")
    stack.autopilot()
    mission, log = tmp_path / "survey.plan", tmp_path / "flight.mcap"
    survey_with_helix(mission)
    flown = groundstation(
        stack, "run", str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh
    )
    assert flown.returncode == 0, flown.stderr[-2000:]
    topics = read_topics(log)
    truth = by_time(topics["sim/truth"], "x", "y", "z", "psi")
    tracked = [r for r in topics["control/setpoint"] if r["x"] is not None]  # null: disarmed
    setpoint = by_time(tracked, "x", "y", "z", "psi")
    seq = by_time(topics["status"], "mission_seq")
    common = sorted(set(truth) & set(setpoint) & set(seq))
    assert len(common) > 2000
    err = np.array(
        [[a - b for a, b in zip(setpoint[t][:3], truth[t][:3], strict=True)] for t in common]
    )
    item = np.array([seq[t][0] for t in common])
    legs = item <= 1
    # The reference lies on the path, so the distance to it bounds the cross-track error.
    assert np.max(np.linalg.norm(err[legs], axis=1)) < 0.2
    helix = np.flatnonzero(item == HELIX_SEQ)
    on_circle = helix[len(helix) // 5 :]  # after the entry leg onto the circle
    assert on_circle.size > 500
    assert np.max(np.linalg.norm(err[on_circle], axis=1)) < 0.05
    radius = [math.hypot(truth[common[i]][0] - 6.0, truth[common[i]][1] - 9.0) for i in on_circle]
    assert max(abs(r - 3.0) for r in radius) < 0.05
    heading = [truth[common[i]][3] for i in on_circle]
    assert max(abs(math.degrees(h) - 30.0) for h in heading) < 1.0
    reached = [r for r in topics["status"] if r["mission_seq"] == HELIX_SEQ]
    assert reached, "the helix item was flown"


def test_the_mission_persists_across_an_autopilot_restart(stack, tmp_path):
    stack.sitl("--lockstep")
    autopilot = stack.autopilot()
    stack.wait_heartbeat()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    assert groundstation(stack, "upload", str(mission)).returncode == 0
    autopilot.stop(signal.SIGKILL)
    stack.autopilot()
    back = tmp_path / "back.plan"
    downloaded = groundstation(stack, "download", str(back), "--wait", "15")
    assert downloaded.returncode == 0, downloaded.stderr
    sent = json.loads(mission.read_text())["mission"]["items"]
    got = json.loads(back.read_text())["mission"]["items"]
    assert [i["command"] for i in got] == [i["command"] for i in sent]
    for a, b in zip(sent, got, strict=True):
        assert b["params"][4:6] == pytest.approx(a["params"][4:6], abs=1e-3)


def test_a_mission_stopped_by_the_navigation_failsafe_ends_the_run_with_the_reason(stack, tmp_path):
    scenario = tmp_path / "dropout.toml"
    scenario.write_text(
        'name = "dropout"\n[[event]]\nat = 2.0\ntype = "nav-dropout"\nduration = 3.0\n'
    )
    stack.sitl("--lockstep", "--scenario", str(scenario))
    stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    flown = groundstation(stack, "run", str(mission), timeout=120)
    assert flown.returncode != 0  # the vehicle holds until an operator acts: not complete
    assert "mission interrupted: vehicle in failsafe" in flown.stderr
    assert "navigation fix lost" in flown.stderr
