"""Hostile datagrams at running processes mid-mission (tools/fuzz_stack.py, bounded): both
survive, the mission completes, every rejection is counted and none was by luck. A burst of
valid requests, more than the vehicle can answer, does not stop the mission either. The same
inputs, generated, at the parser and the services in process: tests/unit (test_endpoint,
test_mission_service, test_param_service)."""

import json
import math
import socket
import subprocess

from pymavlink.dialects.v20 import common as mavlink

from tests.support.bus import Inbox, outside_session, wait_for
from tests.support.missions import by_time, read_topics, survey_with_helix
from tests.support.text import number
from tools.fuzz_stack import fuzz_during_mission
from tools.stack import BIN


def test_processes_fly_a_mission_through_hostile_datagrams(stack, tmp_path):
    sim = stack.sitl("--lockstep")
    autopilot = stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    fuzz_during_mission(stack, mission, count=3000)
    assert sim.alive() and autopilot.alive()
    assert autopilot.stop() == 0 and sim.stop() == 0
    ap_out, sim_out = autopilot.output(), sim.output()
    assert number(ap_out, "bad datagrams sim") == 0  # the simulator's link was not fuzzed...
    assert number(ap_out, "gcs") > 500 and number(sim_out, "bad datagrams") > 500  # ...these
    assert number(ap_out, "failed messages") == 0  # each refused by a check, none by luck
    assert number(ap_out, "refused commands") > 50


def burst_of_requests(sysid: int, datagrams: int = 20) -> list[bytes]:
    """``datagrams`` UDP datagrams of 64 KB, each packed with ~2600 valid PARAM_REQUEST_READ
    frames from another ground station: ~52,000 requests in all."""
    other_gcs = mavlink.MAVLink(None, srcSystem=254, srcComponent=190)
    frame = other_gcs.param_request_read_encode(sysid, 1, b"ADRC_X_WC", -1).pack(other_gcs)
    return [frame * (65_000 // len(frame))] * datagrams


def test_a_burst_of_valid_requests_does_not_stop_a_flying_mission(stack, tmp_path):
    """The burst lands on the first leg of the survey: the ground link takes it a bounded
    amount a turn (deferring, and leaving the rest in the socket's buffer), so the loop is
    never stalled into the navigation failsafe; the vehicle tracks its path on through it and
    completes the mission, judged on the recorded log's simulation time."""
    stack.sitl("--lockstep")
    autopilot = stack.autopilot()
    mission, log = tmp_path / "survey.plan", tmp_path / "flight.mcap"
    survey_with_helix(mission)
    stack.wait_heartbeat()
    target = next(iter(stack.gcs().clients))  # the autopilot's ground-link socket
    session = outside_session(stack.zenoh)
    inbox = Inbox()
    subscriber = session.declare_subscriber(f"auv/{stack.sysid}/status", inbox)
    flight = subprocess.Popen(
        [str(BIN / "groundstation"), "--connect", f"udpin:127.0.0.1:{stack.gcs_port}", "run",
         str(mission), "--record", str(log), "--zenoh-endpoint", stack.zenoh],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:

        def on_first_leg() -> list[dict]:
            with inbox.lock:
                rows = [json.loads(payload) for _, payload in inbox.items]
            return [r for r in rows if r["mode"] == "AUTO" and r["mission_seq"] == 1]

        assert wait_for(lambda: on_first_leg(), timeout=120), "the mission did not start"
        burst_t = max(r["t"] for r in on_first_leg())
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            for datagram in burst_of_requests(stack.sysid):
                sock.sendto(datagram, target)
        _, err = flight.communicate(timeout=200)
    finally:
        subscriber.undeclare()
        session.close()
        if flight.poll() is None:
            flight.kill()
    assert flight.returncode == 0, err[-2000:]
    assert autopilot.stop() == 0
    said = autopilot.output()
    assert "navigation fix lost" not in said and "navigation fix lost" not in err
    assert number(said, "ground link deferred") > 0
    topics = read_topics(log)
    after = [r for r in topics["status"] if r["t"] >= burst_t]
    assert after[-1]["t"] - burst_t > 30.0  # the mission went on for half a minute and more
    # no navigation failsafe; the flying ground station's own messages wait behind the burst
    # (first come, first served), so its GCS failsafe, a warning by default, may come and go
    assert not any("nav" in r["failsafe"] for r in after)
    assert all(r["mode"] == "AUTO" and r["armed"] for r in after if r["t"] < after[-1]["t"] - 5)
    truth = by_time(topics["sim/truth"], "x", "y", "z")
    setpoint = by_time([r for r in topics["control/setpoint"] if r["x"] is not None], "x", "y", "z")
    legs = {round(r["t"], 3) for r in after if 1 <= r["mission_seq"] <= 2}
    common = sorted(legs & set(truth) & set(setpoint))
    assert len(common) > 1000
    err_m = [math.dist(setpoint[t], truth[t]) for t in common]
    assert max(err_m) < 0.2  # on its path throughout the burst and after it
