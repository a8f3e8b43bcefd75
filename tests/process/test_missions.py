"""Missions through the whole stack: flown by `groundstation run` in lockstep and judged from
the MCAP log it records; kept across an autopilot restart. The autopilot has its default
identity (ArduPilot's: item 0 is home, so a plan's items fly from seq 1) unless a test says."""

import json
import math
import signal

import numpy as np
import pytest
from pymavlink import mavutil

from auvlink.geo import GeoOrigin
from auvlink.mavlink.modes import Mode
from tests.support.gcs import fly_until, start_recorder
from tests.support.missions import HELIX_SEQ, by_time, read_topics, survey_with_helix
from tests.support.processes import groundstation

M = mavutil.mavlink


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
    legs = (item >= 1) & (item <= 2)  # the two waypoints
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


def run_survey_under(stack, tmp_path, scenario: str, timeout: float):
    """`groundstation run` of the survey, the simulator playing ``scenario`` (TOML) in lockstep."""
    path = tmp_path / "scenario.toml"
    path.write_text(scenario)
    stack.sitl("--lockstep", "--scenario", str(path))
    stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    return groundstation(stack, "run", str(mission), timeout=timeout)


def test_a_mission_stopped_by_the_navigation_failsafe_ends_the_run_with_the_reason(stack, tmp_path):
    dropout = 'name = "dropout"\n[[event]]\nat = 2.0\ntype = "nav-dropout"\nduration = 3.0\n'
    flown = run_survey_under(stack, tmp_path, dropout, timeout=120)
    assert flown.returncode != 0  # the vehicle holds until an operator acts: not complete
    assert "mission interrupted: vehicle in failsafe" in flown.stderr
    assert "navigation fix lost" in flown.stderr


LEG_SPEED = 0.5
"""The survey's first legs fly at the cruise speed (MissionLimits' default)."""
VEHICLE_MAX_SPEED = 1.2


def test_auto_sent_again_after_the_navigation_failsafe_goes_on_from_the_vehicle_at_leg_speed(
    stack, tmp_path
):
    """3 s of dropout trips the latch mid-leg; after 15 s latched, AUTO again. The plan's clock
    ran on through the latch: the reference jumped 7.8 m ahead and the vehicle chased it at
    1.65 m/s. Now the leg goes on from where the vehicle is, at the leg's speed."""
    log = tmp_path / "resume.mcap"
    recorder = start_recorder(stack, log)
    dropout = 'name = "dropout"\n[[event]]\nat = 2.0\ntype = "nav-dropout"\nduration = 3.0\n'
    flown = run_survey_under(stack, tmp_path, dropout, timeout=120)
    assert "navigation fix lost" in flown.stderr, flown.stderr[-2000:]
    latched_at = stack.sim_time(timeout=10.0)
    fly_until(stack, latched_at + 15.0)
    assert stack.set_mode(Mode.AUTO).result == M.MAV_RESULT_ACCEPTED
    resumed_at = stack.sim_time()
    fly_until(stack, resumed_at + 25.0)
    assert recorder.stop() == 0
    topics = read_topics(log)
    truth = {r["t"]: r for r in topics["sim/truth"]}
    rows = [r for r in topics["control/setpoint"] if r["t"] >= resumed_at - 0.5]
    tracked = [r for r in rows if r["x"] is not None]  # null: at zero thrust, latched
    assert len(tracked) > 1500, "the mission went on after AUTO"
    first = tracked[0]
    there = truth[min(truth, key=lambda t: abs(t - first["t"]))]
    gap = math.dist((first["x"], first["y"], first["z"]), (there["x"], there["y"], there["z"]))
    assert gap < 0.3, f"the resumed reference starts {gap:.2f} m from the vehicle"
    ref_speed = max(math.hypot(r["vx"], r["vy"], r["vz"]) for r in tracked)
    assert ref_speed <= LEG_SPEED + 1e-6, ref_speed
    after = [r for t, r in truth.items() if t >= first["t"]]
    vehicle_speed = max(math.hypot(r["u"], r["v"], r["w"]) for r in after)
    assert vehicle_speed < VEHICLE_MAX_SPEED, vehicle_speed


def test_a_failsafe_that_only_warns_lets_the_run_go_on_to_the_end(stack, tmp_path):
    """A low battery (BATT_FS_LOW_ACT 1, warn) makes the HEARTBEAT CRITICAL while the vehicle
    flies on in AUTO: `groundstation run` says so and follows the mission to its end."""
    drain = (
        'name = "drain"\ntime_base = "armed"\n'
        '[[event]]\nat = 5.0\ntype = "battery-drain"\nremaining = 0.15\n'
    )
    flown = run_survey_under(stack, tmp_path, drain, timeout=180)
    assert flown.returncode == 0, flown.stderr[-2000:]
    said = flown.stdout  # the vehicle's texts go where the progress bar writes its lines
    assert "vehicle: Battery 1 is low" in said, said
    assert "vehicle in failsafe (Battery 1 is low" in said and "the mission goes on" in said


# A QGroundControl plan as an ArduSub user writes it: home, a jump, a loiter, a return.

NORTH_OF_HOME_M = 40.0
SIDE_M = 3.0
"""The plan's legs, m, flown at the default 0.5 m/s: the tests judge the items' order, the
loiters and the return, which short legs show as well as long ones, in less simulated time."""


def qgc_survey(path):
    """Global-frame items about the autopilot's default origin, a DO_JUMP back to the first
    waypoint (by its doJumpId, 11) once, a 4 s LOITER_TIME, and RTL; the planned home is 40 m
    north, on land (12 m up): an ArduPilot vehicle keeps its own home, and returns there."""
    origin, rel = GeoOrigin(), M.MAV_FRAME_GLOBAL_RELATIVE_ALT

    def at(x, y, depth):
        g = origin.to_geodetic(x, y, depth)
        return [g.lat, g.lon, g.alt]

    items = [
        (11, M.MAV_CMD_NAV_WAYPOINT, rel, [0, 0.5, 0, None, *at(SIDE_M, 0.0, 2.0)]),
        (12, M.MAV_CMD_NAV_WAYPOINT, rel, [0, 0.5, 0, None, *at(SIDE_M, SIDE_M, 2.0)]),
        (13, M.MAV_CMD_NAV_LOITER_TIME, rel, [4, 0, 0, 0, *at(0.0, SIDE_M, 3.0)]),
        (14, M.MAV_CMD_DO_JUMP, M.MAV_FRAME_MISSION, [11, 1, 0, 0, 0, 0, 0]),
        (15, M.MAV_CMD_NAV_RETURN_TO_LAUNCH, M.MAV_FRAME_MISSION, [0, 0, 0, 0, 0, 0, 0]),
    ]
    home = origin.to_geodetic(NORTH_OF_HOME_M, 0.0, 0.0)
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": M.MAV_AUTOPILOT_ARDUPILOTMEGA,
            "vehicleType": M.MAV_TYPE_SUBMARINE,
            "cruiseSpeed": 0.5,
            "hoverSpeed": 0.5,
            "plannedHomePosition": [home.lat, home.lon, 12.0],
            "items": [
                {
                    "type": "SimpleItem",
                    "autoContinue": True,
                    "command": c,
                    "doJumpId": jump_id,
                    "frame": f,
                    "params": p,
                }
                for jump_id, c, f, p in items
            ],
        },
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
    }
    path.write_text(json.dumps(doc))


def visits(status_rows) -> list[int]:
    """The items AUTO flew, in order (consecutive repeats merged)."""
    seqs = [r["mission_seq"] for r in status_rows if r["mode"] == "AUTO"]
    return [s for i, s in enumerate(seqs) if i == 0 or s != seqs[i - 1]]


@pytest.mark.parametrize(
    ("identity", "flown"),
    [("ardupilot", [1, 2, 3, 1, 2, 3, 5]), ("generic", [0, 1, 2, 0, 1, 2, 4])],
)
def test_a_qgc_plan_with_home_a_jump_and_a_loiter_flies_end_to_end(
    stack, tmp_path, identity, flown
):
    stack.sitl("--lockstep")
    stack.autopilot("--identity", identity)
    mission, log = tmp_path / "survey.plan", tmp_path / "flight.mcap"
    qgc_survey(mission)
    run = groundstation(
        stack, "run", str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert f"mission {mission} complete" in run.stdout
    assert "Jump 1/1" in run.stdout  # the vehicle's STATUSTEXT, as ArduPilot words it
    topics = read_topics(log)
    status = topics["status"]
    assert visits(status) == flown
    loiter = flown[2]
    truth = by_time(topics["sim/truth"], "x", "y", "z")
    at_loiter = sorted(
        r["t"]
        for r in status
        if r["mission_seq"] == loiter
        and round(r["t"], 3) in truth
        and math.dist(truth[round(r["t"], 3)], (0.0, SIDE_M, 3.0)) < 0.5
    )
    # two loiters of 4 s of simulation time, each within half a metre of the point
    assert len(at_loiter) > 2 * 4.0 * 50
    end = truth[max(truth)]
    assert math.dist(end, (0.0, 0.0, 0.0)) < 1.0  # RTL: the vehicle's home, not the planned one


def test_a_bad_upload_while_a_mission_flies_is_refused_and_changes_nothing(stack, tmp_path):
    """The vehicle loiters without end at item 3 (LOITER_UNLIM) when a plan whose jump targets
    itself arrives: refused with its code and the reason, and the mission flying stays."""
    stack.sitl("--lockstep")
    stack.autopilot()
    mission = tmp_path / "survey.plan"
    qgc_survey(mission)
    doc = json.loads(mission.read_text())
    doc["mission"]["items"][2]["command"] = M.MAV_CMD_NAV_LOITER_UNLIM
    mission.write_text(json.dumps(doc))
    assert groundstation(stack, "upload", str(mission)).returncode == 0
    stack.wait_heartbeat()
    stack.send_gcs_heartbeat()
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    assert stack.command(M.MAV_CMD_MISSION_START, 0, 0).result == M.MAV_RESULT_ACCEPTED
    assert stack.recv("MISSION_CURRENT", 30.0, lambda m: m.seq == 3) is not None
    stack.close_gcs()
    doc["mission"]["items"][3]["params"][0] = 14  # the jump now targets itself
    bad = tmp_path / "bad.plan"
    bad.write_text(json.dumps(doc))
    refused = groundstation(stack, "upload", str(bad))
    assert refused.returncode == 2
    assert "MAV_MISSION_INVALID_PARAM1" in refused.stderr and "itself" in refused.stderr
    back = tmp_path / "back.plan"
    assert groundstation(stack, "download", str(back)).returncode == 0
    kept = json.loads(back.read_text())["mission"]["items"]
    assert [i["params"][0] for i in kept][3] == 1  # the jump in force: to seq 1, as sent
    current = stack.recv("MISSION_CURRENT", 10.0)
    assert (current.seq, current.total) == (3, 6)  # still loitering at item 3
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.custom_mode == 3 and hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
