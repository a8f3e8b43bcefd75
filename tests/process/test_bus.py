"""The processes on the Zenoh bus: every topic reaches an outside session in any start order,
and a recording of a lockstep run holds every message that was published."""

import json
import time

import pytest
from mcap.reader import make_reader

from auvlink.mavlink.modes import Mode
from tests.support.bus import outside_session
from tests.support.gcs import fly_until, start_recorder
from tests.support.logs import wait_until_recorded
from tests.support.missions import topic_counts
from tools.stack import Stack, published_counts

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
        stack.set_mode(Mode.POSHOLD)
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
    recorder = start_recorder(stack, path)
    sim = stack.sitl("--lockstep", "--current", "0.2,0,0")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(Mode.POSHOLD)
    assert stack.arm().result == 0
    fly_until(stack, 30.0)
    assert ap.stop() == 0 and sim.stop() == 0
    published = published_counts(sim.output()) | published_counts(ap.output())
    assert published["nav/estimate"] > 1000  # a real lockstep run, not a trickle
    total = sum(published.values())
    wait_until_recorded(path, total)
    assert recorder.stop() == 0
    assert topic_counts(path) == published


def test_a_recorder_started_first_gets_a_real_time_run_from_its_first_record(stack, tmp_path):
    """Zenoh drops the puts a publisher makes before it has heard of the subscriber; the
    processes hold their first records until the recorder's subscription has reached them."""
    path = tmp_path / "run.mcap"
    recorder = start_recorder(stack, path)
    sim = stack.sitl()
    ap = stack.autopilot()
    stack.wait_heartbeat()
    fly_until(stack, 2.0)
    assert ap.stop() == 0 and sim.stop() == 0
    published = published_counts(sim.output()) | published_counts(ap.output())
    assert published["sim/truth"] > 100
    total = sum(published.values())
    wait_until_recorded(path, total)
    assert recorder.stop() == 0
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


def test_two_vehicles_share_one_bus_each_under_its_own_system_id(stack, tmp_path):
    """Two stacks of different --instance on one --zenoh-endpoint (the first process there
    listens, the other three connect): an outside session sees every topic of both, under
    auv/<sysid>/..., and each vehicle's records carry its own simulation clock."""
    (tmp_path / "second").mkdir()
    second = Stack(tmp_path / "second")
    second.zenoh = stack.zenoh
    seen: dict[str, list[float]] = {}

    def on_sample(sample):
        record = json.loads(sample.payload.to_bytes())  # viz/pose is stamped otherwise
        seen.setdefault(str(sample.key_expr), []).append(record.get("t"))

    session = outside_session(stack.zenoh)
    sub = session.declare_subscriber("auv/**", on_sample)
    try:
        for s in (stack, second):
            s.sitl("--lockstep")
            s.autopilot()
        for s in (stack, second):
            s.wait_heartbeat()
        assert second.sysid != stack.sysid
        expected = {f"auv/{s.sysid}/{t}" for s in (stack, second) for t in TOPICS}
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not expected <= set(seen):
            time.sleep(0.1)
    finally:
        sub.undeclare()
        session.close()
        second.close()
    assert expected <= set(seen), f"missing {expected - set(seen)}"
    assert {key.split("/")[1] for key in seen} == {str(stack.sysid), str(second.sysid)}
    for key, stamps in seen.items():
        if key.endswith("/sim/truth"):
            assert stamps == sorted(stamps), key  # one clock per key: no vehicle's in another's
