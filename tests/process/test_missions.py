"""Missions through the whole stack: flown by `groundstation run` in lockstep and judged from
the MCAP log it records; kept across an autopilot restart."""

import json
import math
import signal
import subprocess

import numpy as np
import pytest
from mcap.reader import make_reader
from pymavlink import mavutil

from tools.stack import BIN

M = mavutil.mavlink
HELIX_SEQ = 4


def groundstation(stack, *args, timeout=240):
    return subprocess.run(
        [str(BIN / "groundstation"), "--connect", f"udpin:127.0.0.1:{stack.gcs_port}", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def plan(path, items):
    """A QGroundControl .plan file of simple items (command, frame, params[7])."""
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "test",
        "mission": {
            "items": [
                {
                    "type": "SimpleItem",
                    "command": c,
                    "frame": f,
                    "params": p,
                    "autoContinue": True,
                    "doJumpId": i + 1,
                }
                for i, (c, f, p) in enumerate(items)
            ]
        },
    }
    path.write_text(json.dumps(doc))


def survey_with_helix(path):
    local, nan = M.MAV_FRAME_LOCAL_NED, None
    plan(
        path,
        [
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.3, 0, nan, 6.0, 0.0, 2.0]),
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.3, 0, nan, 6.0, 6.0, 3.0]),
            (M.MAV_CMD_DO_CHANGE_SPEED, local, [1, 0.4, -1, 0, 0, 0, 0]),
            (M.MAV_CMD_CONDITION_YAW, local, [30, 0, 0, 0, 0, 0, 0]),
            (M.MAV_CMD_NAV_LOITER_TURNS, local, [1, 0, 3.0, 0, 6.0, 9.0, 5.0]),
        ],
    )


def read_log(path):
    topics: dict[str, list[dict]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topic = channel.topic.split("/", 2)[2]
            topics.setdefault(topic, []).append(json.loads(message.data))
    return topics


def by_time(rows, *fields):
    return {round(r["t"], 3): tuple(r[f] for f in fields) for r in rows}


def test_waypoints_and_a_helix_fly_accurately_in_lockstep(stack, tmp_path):
    stack.sitl("--lockstep")
    stack.autopilot()
    mission, log = tmp_path / "survey.plan", tmp_path / "flight.mcap"
    survey_with_helix(mission)
    flown = groundstation(
        stack, "run", str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh
    )
    assert flown.returncode == 0, flown.stderr[-2000:]
    topics = read_log(log)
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
