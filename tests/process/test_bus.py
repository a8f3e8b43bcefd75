"""The processes on the Zenoh bus: every topic reaches an outside session in any start order,
and a recording of a lockstep run holds every message that was published."""

import json
import time

import pytest
import zenoh
from mcap.reader import make_reader

from tools.stack import published_counts

TOPICS = {
    "sim/truth",
    "nav/estimate",
    "control/setpoint",
    "control/disturbance",
    "control/command",
    "status",
    "viz/pose",
    "power",
}


def outside_session(endpoint: str) -> zenoh.Session:
    """A user's own Zenoh peer, multicast scouting off, connecting to the rendezvous (it retries
    until something listens there, so it may start first)."""
    cfg = zenoh.Config()
    cfg.insert_json5("mode", json.dumps("peer"))
    cfg.insert_json5("scouting/multicast/enabled", "false")
    cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
    cfg.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
    return zenoh.open(cfg)


@pytest.mark.parametrize("order", ["sim-autopilot-session", "session-autopilot-sim"])
def test_an_outside_session_sees_every_topic(stack, order):
    seen: dict[str, int] = {}

    def on_sample(sample):
        key = str(sample.key_expr)
        seen[key] = seen.get(key, 0) + 1

    def start_session():
        session = outside_session(stack.zenoh)
        sub = session.declare_subscriber("auv/**", on_sample)
        return session, sub

    if order.startswith("session"):
        time.sleep(0.1)
        session, sub = start_session()
        stack.autopilot()
        stack.sitl("--lockstep")
    else:
        stack.sitl("--lockstep")
        stack.autopilot()
        time.sleep(1.0)
        session, sub = start_session()
    try:
        stack.wait_heartbeat()
        stack.set_mode(16)
        assert stack.arm().result == 0
        deadline = time.time() + 10
        expected = {f"auv/{stack.sysid}/{t}" for t in TOPICS}
        while time.time() < deadline and not expected <= set(seen):
            time.sleep(0.1)
    finally:
        sub.undeclare()
        session.close()
    assert expected <= set(seen), f"missing {expected - set(seen)}"


def test_every_topic_flows_before_arming_and_the_setpoint_says_nothing_is_tracked(stack):
    """A recorder started on an idle vehicle gets every topic: the setpoint of a disarmed
    vehicle comes with null axes rather than not at all."""
    setpoints: list[dict] = []
    seen: set[str] = set()

    def on_sample(sample):
        key = str(sample.key_expr)
        seen.add(key)
        if key.endswith("/control/setpoint"):
            setpoints.append(json.loads(sample.payload.to_bytes()))

    stack.sitl()
    stack.autopilot()
    session = outside_session(stack.zenoh)
    sub = session.declare_subscriber("auv/**", on_sample)
    try:
        stack.wait_heartbeat()
        expected = {f"auv/{stack.sysid}/{t}" for t in TOPICS}
        deadline = time.time() + 10
        while time.time() < deadline and not (expected <= seen and len(setpoints) > 10):
            time.sleep(0.1)
    finally:
        sub.undeclare()
        session.close()
    assert expected <= seen, f"missing {expected - seen}"
    assert setpoints and all(sp["x"] is None and sp["psi"] is None for sp in setpoints)
    assert all(isinstance(sp["t"], float) for sp in setpoints)


def test_a_recording_of_a_lockstep_run_loses_nothing(stack, tmp_path):
    path = tmp_path / "run.mcap"
    recorder = stack.recorder(path)
    time.sleep(1.5)
    sim = stack.sitl("--lockstep", "--current", "0.2,0,0")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(16)
    assert stack.arm().result == 0
    time.sleep(4.0)
    assert ap.stop() == 0 and sim.stop() == 0
    time.sleep(1.0)
    assert recorder.stop() == 0
    published = published_counts(sim.output()) | published_counts(ap.output())
    assert published["nav/estimate"] > 1000  # a real lockstep run, not a trickle
    with open(path, "rb") as f:
        counts: dict[str, int] = {}
        for _, channel, _ in make_reader(f).iter_messages():
            topic = channel.topic.split("/", 2)[2]
            counts[topic] = counts.get(topic, 0) + 1
    assert counts == published


def test_a_recorder_started_first_gets_a_real_time_run_from_its_first_record(stack, tmp_path):
    """Zenoh drops the puts a publisher makes before it has heard of the subscriber; the
    processes hold their first records until the recorder's subscription has reached them."""
    path = tmp_path / "run.mcap"
    recorder = stack.recorder(path)
    stack.wait_bus()
    sim = stack.sitl()
    ap = stack.autopilot()
    stack.wait_heartbeat()
    time.sleep(2.0)
    assert ap.stop() == 0 and sim.stop() == 0
    time.sleep(0.5)
    assert recorder.stop() == 0
    published = published_counts(sim.output()) | published_counts(ap.output())
    assert published["sim/truth"] > 100
    with open(path, "rb") as f:
        counts: dict[str, int] = {}
        first_truth = None
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            topic = channel.topic.split("/", 2)[2]
            counts[topic] = counts.get(topic, 0) + 1
            if topic == "sim/truth" and first_truth is None:
                first_truth = json.loads(message.data)["t"]
    assert first_truth == 0.0
    assert counts == published
