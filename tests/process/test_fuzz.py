"""Hostile datagrams at running processes mid-mission (tools/fuzz_stack.py, bounded): both
survive, the mission completes, every rejection is counted and none was by luck. A burst of
valid requests, more than the vehicle can answer, does not stop the mission either. Hostile
ground stations on a `--gcs udpin:` link: junk that would take the link over, a partial frame
that would swallow what follows, another station breaking an upload, a refused command that
would change the mode. The same inputs, generated, at the parser and the services in process:
tests/unit (test_endpoint, test_mission_service, test_param_service, test_position_targets)."""

import json
import math
import socket
import subprocess
import time
from dataclasses import replace

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink

from auvlink.geo import GeoOrigin
from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint
from auvlink.mavlink.mission_items import item_to_message
from auvlink.mavlink.modes import Mode
from tests.support.bus import Inbox, outside_session, wait_for
from tests.support.missions import by_time, read_topics, survey_with_helix, waypoints
from tests.support.text import number
from tools.fuzz_stack import fuzz_during_mission
from tools.stack import BIN

M = mavutil.mavlink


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


# --- hostile ground stations on a `--gcs udpin:` link (issue 22) --------------------------------

UNKNOWN_ID_FRAME = bytes.fromhex("fd0000000001014c4c4c0000")
"""A MAVLink 2 frame of an id no dialect has: pymavlink cannot check its CRC."""


class Client:
    """A ground station of its own system id speaking to the autopilot's udpin port: real UDP,
    MAVLink 2 (the autopilot answers whoever spoke last, so each waits for its answers)."""

    def __init__(self, port: int, system: int) -> None:
        self.link = MavEndpoint(LinkAddress("udpout", "127.0.0.1", port), system, 190)
        self._unread: list = []
        """Messages received but not yet looked at (a datagram may bring several)."""

    def send(self, msg) -> None:
        self.link.send(msg)

    def send_bytes(self, data: bytes) -> None:
        self.link.sock.sendto(data, self.link.peer)

    def expect(self, kind: str | tuple[str, ...], condition=None, timeout: float = 10.0):
        """The next message of ``kind`` (one of them; meeting ``condition``) within ``timeout``
        s, or None; the others are read past."""
        kinds = (kind,) if isinstance(kind, str) else kind
        deadline = time.monotonic() + timeout
        while True:
            while self._unread:
                msg = self._unread.pop(0)
                if msg.get_type() in kinds and (condition is None or condition(msg)):
                    return msg
            if time.monotonic() >= deadline:
                return None
            self._unread = self.link.wait_recv(0.05)

    def command(self, sysid: int, command: int, *params: float):
        """A COMMAND_LONG's COMMAND_ACK (sent again each second it does not come)."""
        for _ in range(10):
            p = [*params, *[0.0] * (7 - len(params))]
            self.send(mavlink.MAVLink_command_long_message(sysid, 1, command, 0, *p))
            ack = self.expect("COMMAND_ACK", lambda m: m.command == command, timeout=1.0)
            if ack is not None:
                return ack
        raise AssertionError(f"no COMMAND_ACK for command {command}")

    def upload(self, sysid: int, items) -> int:
        """A whole mission upload; the MISSION_ACK's result."""
        self.send(mavlink.MAVLink_mission_count_message(sysid, 1, len(items), 0))
        while True:
            msg = self.expect(("MISSION_REQUEST", "MISSION_ACK"))
            assert msg is not None, "the upload stalled"
            if msg.get_type() == "MISSION_ACK":
                return msg.type
            self.send(item_to_message(items[msg.seq], sysid, 1, as_int=True))

    def mode(self) -> int:
        """The custom mode of the newest HEARTBEAT (read for a little over one period)."""
        newest, deadline = None, time.monotonic() + 1.5
        while time.monotonic() < deadline or newest is None:
            hb = self.expect("HEARTBEAT", timeout=5.0)
            assert hb is not None, "the vehicle stopped sending HEARTBEAT"
            newest = hb
        return newest.custom_mode

    def close(self) -> None:
        self.link.close()


@pytest.fixture
def udpin(stack):
    """sitl and an autopilot listening for its ground stations (`--gcs udpin:`) on the
    stack's instance, and the first ground station (system 255), heard by the vehicle."""
    stack.sitl("--lockstep")
    stack.autopilot("--gcs", f"udpin:127.0.0.1:{stack.gcs_port}")
    gcs = Client(stack.gcs_port, 255)
    deadline = time.monotonic() + 30.0
    while gcs.expect("HEARTBEAT", timeout=0.5) is None:
        assert time.monotonic() < deadline, "no HEARTBEAT from the autopilot"
        gcs.send(mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3))
    yield gcs
    gcs.close()


def test_a_refused_reposition_leaves_the_mission_flying(stack, udpin):
    """Issue 22 item 4: DENIED, and nothing changed (no GUIDED, the mission not abandoned)."""
    gcs, sysid = udpin, stack.sysid
    assert gcs.upload(sysid, waypoints(3)) == M.MAV_MISSION_ACCEPTED
    custom = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert gcs.command(sysid, M.MAV_CMD_DO_SET_MODE, custom, Mode.AUTO).result == 0
    for _ in range(50):  # the first fix arrives soon after start
        if gcs.command(sysid, M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0:
            break
        time.sleep(0.2)
    far = GeoOrigin().to_geodetic(370_000.0, 0.0, 5.0)
    deep = GeoOrigin().to_geodetic(10.0, 0.0, 5000.0)
    for goal in (far, deep):
        gcs.send(
            mavlink.MAVLink_command_int_message(
                sysid,
                1,
                M.MAV_FRAME_GLOBAL_INT,
                M.MAV_CMD_DO_REPOSITION,
                0,
                0,
                -1,
                M.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE,
                0,
                math.nan,
                round(goal.lat * 1e7),
                round(goal.lon * 1e7),
                goal.alt,
            )  # fmt: skip
        )
        ack = gcs.expect("COMMAND_ACK", lambda m: m.command == M.MAV_CMD_DO_REPOSITION)
        assert ack is not None and ack.result == M.MAV_RESULT_DENIED
    assert gcs.mode() == Mode.AUTO


def test_a_junk_datagram_from_another_port_does_not_take_the_link(stack, udpin):
    """Issue 22 item 5: the vehicle goes on talking to its ground station, not to the junk."""
    junk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        junk.bind(("127.0.0.1", 0))
        junk.settimeout(0.1)
        junk.sendto(bytes(range(7)) + UNKNOWN_ID_FRAME, ("127.0.0.1", stack.gcs_port))
        heard = to_junk = 0
        deadline = time.monotonic() + 2.0
        while time.monotonic() < deadline:
            heard += len(udpin.link.wait_recv(0.05))
            try:
                while junk.recvfrom(4096):
                    to_junk += 1
            except TimeoutError:
                pass
        assert to_junk == 0 and heard > 20, (to_junk, heard)
    finally:
        junk.close()


def test_a_partial_frame_does_not_swallow_the_next_datagrams(stack, udpin):
    """Issue 22 item 6: after a two-byte `fd ff`, a MAVLink 1 request and a datagram of two
    frames are each answered."""
    gcs, sysid = udpin, stack.sysid
    v1 = mavlink.MAVLink(None, 255, 190)
    request = mavlink.MAVLink_command_long_message(
        sysid, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0
    )
    home = mavlink.MAVLink_command_long_message(
        sysid, 1, M.MAV_CMD_GET_HOME_POSITION, 0, 0, 0, 0, 0, 0, 0, 0
    )
    gcs.send_bytes(b"\xfd\xff")
    gcs.send_bytes(request.pack(v1, force_mavlink1=True))
    assert gcs.expect("COMMAND_ACK", lambda m: m.command == M.MAV_CMD_REQUEST_MESSAGE)
    gcs.send_bytes(b"\xfd\xff")
    gcs.send_bytes(request.pack(v1) + home.pack(v1))
    acks = set()
    deadline = time.monotonic() + 10.0
    while len(acks) < 2 and time.monotonic() < deadline:
        ack = gcs.expect("COMMAND_ACK", timeout=0.5)
        if ack is not None:
            acks.add(ack.command)
    assert acks == {M.MAV_CMD_REQUEST_MESSAGE, M.MAV_CMD_GET_HOME_POSITION}


def test_another_ground_station_cannot_break_or_block_an_upload(stack, udpin):
    """Issue 22 item 8: system 254's CLEAR_ALL is DENIED during 255's upload, which goes on;
    items beyond the count do not keep an upload alive, and 254 may upload once it is over."""
    first, sysid = udpin, stack.sysid
    other = Client(stack.gcs_port, 254)
    try:
        items = waypoints(2)
        first.send(mavlink.MAVLink_mission_count_message(sysid, 1, 2, 0))
        assert first.expect("MISSION_REQUEST", lambda m: m.seq == 0)
        other.send(mavlink.MAVLink_mission_clear_all_message(sysid, 1, 0))
        denied = other.expect("MISSION_ACK", lambda m: m.target_system == 254)
        assert denied is not None and denied.type == M.MAV_MISSION_DENIED
        first.send(item_to_message(items[0], sysid, 1, as_int=True))
        assert first.expect("MISSION_REQUEST", lambda m: m.seq == 1)
        first.send(item_to_message(items[1], sysid, 1, as_int=True))
        done = first.expect("MISSION_ACK", lambda m: m.target_system == 255)
        assert done is not None and done.type == M.MAV_MISSION_ACCEPTED

        first.send(mavlink.MAVLink_mission_count_message(sysid, 1, 3, 0))
        assert first.expect("MISSION_REQUEST", lambda m: m.seq == 0)
        beyond = replace(waypoints(1)[0], seq=9)
        results = []
        deadline = time.monotonic() + 15.0
        while M.MAV_MISSION_OPERATION_CANCELLED not in results:
            assert time.monotonic() < deadline, f"the upload never timed out: {results}"
            first.send(item_to_message(beyond, sysid, 1, as_int=True))
            ack = first.expect("MISSION_ACK", timeout=0.2)
            if ack is not None:
                results.append(ack.type)
        assert set(results) == {M.MAV_MISSION_INVALID_SEQUENCE, M.MAV_MISSION_OPERATION_CANCELLED}
        other.send(mavlink.MAVLink_mission_count_message(sysid, 1, 1, 0))
        assert other.expect("MISSION_REQUEST", lambda m: m.target_system == 254)
    finally:
        other.close()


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
