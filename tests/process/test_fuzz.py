"""Bad input, generated: arbitrary datagrams at the link parser, absurd values at the mission and
parameter services. Nothing raises, every rejection is counted, nothing accepted is invalid.
A bounded version; tools/fuzz_stack.py throws the same at running processes."""

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission import MissionLimits, interpret
from autopilot.mavlink.mission_service import MissionService
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.param_service import mav_type
from auvlink.geo import GeoOrigin
from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint
from auvlink.vehicle import load_vehicle

FAST = settings(
    max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
absurd = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 1e9, -1e9, 3.4e38, float("nan"), float("inf")]),
)


def _valid_frame(draw_bytes: bytes) -> bytes:
    sender = mavlink.MAVLink(None, srcSystem=draw_bytes[0] if draw_bytes else 1, srcComponent=1)
    return sender.heartbeat_encode(12, 0, 0, 0, 0).pack(sender)


ENDPOINT = MavEndpoint(LinkAddress("udpout", "127.0.0.1", 9), 1, 1)


@FAST
@given(st.binary(max_size=300), st.integers(0, 299), st.integers(0, 255))
def test_the_link_parser_never_raises_and_counts_what_it_drops(data, cut, flip):
    frame = bytearray(_valid_frame(data))
    mutated = bytes(frame[: cut % (len(frame) + 1)]) + data
    if mutated and flip:
        m = bytearray(mutated)
        m[flip % len(m)] ^= flip
        mutated = bytes(m)
    before = ENDPOINT.bad_datagrams
    msgs = ENDPOINT._accept(mutated, ("127.0.0.1", 1))
    assert all(m.get_type() not in ("BAD_DATA", "UNKNOWN") for m in msgs)
    assert msgs or ENDPOINT.bad_datagrams == before + 1


LIMITS = MissionLimits()


def _validate(items):
    interpret(list(items), GeoOrigin(), LIMITS)


def _int_field(v: float) -> int:
    return int(v) if math.isfinite(v) and abs(v) < 2e9 else 0


def _mission_message(kind, seq, command, p1, p2, x, y, z):
    """One mission-protocol message of the kind drawn, with the drawn (absurd) fields."""
    if kind == "count":
        return mavlink.MAVLink_mission_count_message(1, 1, seq % 12, 0)
    if kind == "item":
        return mavlink.MAVLink_mission_item_int_message(
            1, 1, seq % 12, mavlink.MAV_FRAME_LOCAL_NED, command, 0, 1, p1, p2, 0.0, 0.0,
            _int_field(x), _int_field(y), z,
        )  # fmt: skip
    if kind == "request":
        return mavlink.MAVLink_mission_request_int_message(1, 1, seq, 0)
    if kind == "clear":
        return mavlink.MAVLink_mission_clear_all_message(1, 1, 0)
    if kind == "ack":
        return mavlink.MAVLink_mission_ack_message(1, 1, 0, 0)
    return mavlink.MAVLink_mission_request_list_message(1, 1, 0)


KINDS = st.sampled_from(["count", "item", "request", "clear", "ack", "list"])
STEP = st.tuples(KINDS, st.integers(0, 40), st.integers(0, 70_000), absurd, absurd, absurd,
                 absurd, absurd)  # fmt: skip


@FAST
@given(st.lists(STEP, max_size=40))
def test_the_mission_service_survives_any_message_sequence(steps):
    service = MissionService(_validate)
    now = 0.0
    for step in steps:
        service.handle(_mission_message(*step), now)
        service.tick(now)
        now += 0.1
        if service.items:  # whatever was accepted is a mission the vehicle can fly
            interpret(list(service.items), GeoOrigin(), LIMITS)


AUV = load_vehicle("auv")


@FAST
@given(st.sampled_from([s.name for s in Onboard.build(AUV).params.specs]), absurd)
def test_a_parameter_never_leaves_its_range(name, value):
    service = Onboard.build(AUV).params
    spec = next(s for s in service.specs if s.name == name)
    old = service.get(name)
    reply = service.handle(
        mavlink.MAVLink_param_set_message(1, 1, name.encode(), value, mav_type(spec)), 0.0
    )
    assert any(m.get_type() == "PARAM_VALUE" for m in reply)  # always answered
    new = service.get(name)
    assert spec.min <= new <= spec.max
    if not (math.isfinite(value) and spec.min <= value <= spec.max):
        assert new == old


def test_processes_fly_a_mission_through_hostile_datagrams(stack, tmp_path):
    from tests.process.test_missions import survey_with_helix
    from tools.fuzz_stack import fuzz_during_mission

    sim = stack.sitl("--lockstep")
    autopilot = stack.autopilot()
    mission = tmp_path / "survey.plan"
    survey_with_helix(mission)
    fuzz_during_mission(stack, mission, count=3000)
    assert sim.alive() and autopilot.alive()
    assert autopilot.stop() == 0 and sim.stop() == 0
    ap_bad = int(autopilot.output().split("bad datagrams sim 0 gcs ")[1].split(",")[0])
    sim_bad = int(sim.output().split("bad datagrams ")[1].split(",")[0])
    assert ap_bad > 500 and sim_bad > 500  # rejections were counted
    assert "failed messages 0;" in autopilot.output()  # each refused by a check, none by luck
    assert int(autopilot.output().split("refused commands ")[1].split(",")[0]) > 50
