"""The vehicle side of the mission protocol, driven step by step with real MAVLink 2 bytes and
an explicit clock: every request is packed by a ground station's MAVLink object and parsed by
the vehicle's, every answer goes back the same way."""

from __future__ import annotations

import math
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission import MissionError, MissionLimits, interpret
from autopilot.mavlink.mission_service import ITEM_RETRIES, ITEM_TIMEOUT_S, MissionService
from autopilot.mavlink.onboard import Onboard
from auvlink.geo import GeoOrigin
from auvlink.mavlink.mission_items import MISSION, item_to_message, xy_scale
from auvlink.mavlink.statustext import statustext
from auvlink.records import RawMissionItem
from auvlink.vehicle import load_vehicle
from tests.support.missions import same_items
from tests.support.text import number

FENCE = mavlink.MAV_MISSION_TYPE_FENCE
ALL = mavlink.MAV_MISSION_TYPE_ALL


class Wire:
    """Ground station (system ``gcs_id``, component 190) <-> vehicle 1/1, as bytes."""

    def __init__(self, gcs_id: int = 255) -> None:
        self.gcs = mavlink.MAVLink(None, gcs_id, 190)
        self.vehicle = mavlink.MAVLink(None, 1, 1)

    def send(self, service: MissionService, msg, now: float = 0.0):
        parsed = self.vehicle.parse_buffer(msg.pack(self.gcs))[0]
        return self.back(service.handle(parsed, now))

    def back(self, messages):
        return [self.gcs.parse_buffer(m.pack(self.vehicle))[0] for m in messages]


def waypoint(seq: int, north_m: float = 0.0, depth: float = 5.0) -> RawMissionItem:
    return RawMissionItem(
        seq=seq,
        frame=mavlink.MAV_FRAME_LOCAL_NED,
        command=mavlink.MAV_CMD_NAV_WAYPOINT,
        param1=0.0,
        param2=1.0,
        param3=0.0,
        param4=math.nan,
        x=round(north_m * 1e4),
        y=0,
        z=depth,
    )


def count(n: int, mission_type: int = MISSION, target: int = 1):
    return mavlink.MAVLink_mission_count_message(target, 1, n, mission_type)


def item(it: RawMissionItem, as_int: bool = True):
    return item_to_message(it, 1, 1, as_int=as_int)


def kinds(answers):
    return [m.get_type() for m in answers]


def ack_of(answers):
    acks = [m for m in answers if m.get_type() == "MISSION_ACK"]
    assert len(acks) == 1, kinds(answers)
    return acks[0].type


def service(**kwargs) -> MissionService:
    return MissionService(kwargs.pop("validate", lambda items: None), **kwargs)


def upload(svc: MissionService, wire: Wire, items, now: float = 0.0):
    answers = wire.send(svc, count(len(items)), now)
    for it in items:
        assert kinds(answers) == ["MISSION_REQUEST_INT"] and answers[0].seq == it.seq
        answers = wire.send(svc, item(it), now)
    return answers


def test_upload_stores_the_items_and_acks():
    changes = []
    svc = service(on_change=changes.append)
    items = [waypoint(i, north_m=10.0 * i) for i in range(4)]
    answers = upload(svc, Wire(), items)
    assert ack_of(answers) == mavlink.MAV_MISSION_ACCEPTED
    assert answers[0].target_system == 255 and answers[0].target_component == 190
    assert same_items(svc.items, items)
    assert changes == [svc.items]
    assert svc.state == mavlink.MISSION_STATE_NOT_STARTED and not svc.uploading


def test_float_mission_item_is_accepted_and_the_vehicle_switches_to_mission_request():
    svc, wire = service(), Wire()
    wire.send(svc, count(2))
    answers = wire.send(svc, item(waypoint(0, 12.5), as_int=False))
    assert kinds(answers) == ["MISSION_REQUEST"] and answers[0].seq == 1
    wire.send(svc, item(waypoint(1, 20.0), as_int=False))
    stored = svc.items[0]
    assert not stored.is_int and stored.x == pytest.approx(12.5)


@pytest.mark.parametrize("as_int", [False, True])
def test_under_the_ardupilot_identity_items_are_asked_for_with_mission_request(as_int):
    """ArduPilot asks with MISSION_REQUEST (queued_request_send) and takes either item message
    back; DroneKit's commands.upload() answers MISSION_REQUEST only. The generic identity asks
    with MISSION_REQUEST_INT."""
    svc, wire = Onboard.build(load_vehicle("auv")).missions, Wire()
    answers = wire.send(svc, count(3))
    for seq in range(3):
        assert kinds(answers) == ["MISSION_REQUEST"] and answers[0].seq == seq
        answers = wire.send(svc, item(waypoint(seq, 10.0 * seq), as_int=as_int))
    assert ack_of(answers) == mavlink.MAV_MISSION_ACCEPTED and len(svc.items) == 3
    generic = Onboard.build(load_vehicle("auv"), identity="generic").missions
    assert kinds(wire.send(generic, count(2))) == ["MISSION_REQUEST_INT"]


def test_missing_item_is_re_requested_then_the_upload_is_abandoned():
    old = [waypoint(0)]
    svc, wire = service(), Wire()
    upload(svc, wire, old)
    wire.send(svc, count(3), now=10.0)
    wire.send(svc, item(waypoint(0)), now=10.0)
    assert wire.back(svc.tick(10.0 + ITEM_TIMEOUT_S * 0.9)) == []
    t = 10.0
    for _ in range(ITEM_RETRIES):
        t += ITEM_TIMEOUT_S
        again = wire.back(svc.tick(t))
        assert kinds(again) == ["MISSION_REQUEST_INT"] and again[0].seq == 1
    answers = wire.back(svc.tick(t + ITEM_TIMEOUT_S))
    assert ack_of(answers) == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert number(answers[0].text, "item") == 1
    assert not svc.uploading and len(svc.items) == 1


def test_out_of_order_items_are_kept_and_the_gap_re_requested_duplicates_ignored():
    svc, wire = service(), Wire()
    items = [waypoint(i, float(i)) for i in range(3)]
    wire.send(svc, count(3))
    early = wire.send(svc, item(items[2]))
    assert kinds(early) == ["MISSION_REQUEST_INT"] and early[0].seq == 0
    assert wire.send(svc, item(items[2])) == []  # duplicate: no reply, no request storm
    after0 = wire.send(svc, item(items[0]))
    assert after0[0].seq == 1  # 2 is already here
    assert ack_of(wire.send(svc, item(items[1]))) == mavlink.MAV_MISSION_ACCEPTED
    assert [it.x for it in svc.items] == [0, 10000, 20000]


def test_a_refused_item_keeps_the_old_mission_and_says_which():
    def validate(items):
        for it in items:
            if it.frame == mavlink.MAV_FRAME_BODY_FRD:
                raise MissionError(
                    mavlink.MAV_MISSION_UNSUPPORTED_FRAME, it.seq, f"frame {it.frame}"
                )

    svc, wire = service(validate=validate), Wire()
    old = [waypoint(0, 1.0)]
    upload(svc, wire, old)
    bad = [waypoint(0), RawMissionItem(1, mavlink.MAV_FRAME_BODY_FRD, 16, 0, 0, 0, 0, 0, 0, 1)]
    answers = upload(svc, wire, bad)
    assert ack_of(answers) == mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    assert kinds(answers) == ["STATUSTEXT", "MISSION_ACK"]
    assert number(answers[0].text, "item") == 1 and number(answers[0].text, "frame") == 12
    assert len(svc.items) == 1 and svc.items[0].x == 10000


def test_a_crashing_validator_is_a_mission_error_not_a_crash():
    def validate(items):
        raise ZeroDivisionError("bug")

    svc = service(validate=validate)
    answers = upload(svc, Wire(), [waypoint(0)])
    assert ack_of(answers) == mavlink.MAV_MISSION_ERROR
    assert svc.items == ()


def test_a_lost_final_ack_is_repeated_for_the_repeated_last_item():
    svc, wire = service(), Wire()
    items = [waypoint(0), waypoint(1)]
    upload(svc, wire, items)
    assert ack_of(wire.send(svc, item(items[1]))) == mavlink.MAV_MISSION_ACCEPTED
    assert wire.send(svc, item(items[0])) == []


def test_download_answers_int_and_float_requests_with_rescaled_xy():
    svc, wire = service(), Wire()
    upload(svc, wire, [waypoint(0, 12.5), waypoint(1, -3.0)])
    listed = wire.send(svc, mavlink.MAVLink_mission_request_list_message(1, 1, MISSION))
    assert kinds(listed) == ["MISSION_COUNT"] and listed[0].count == 2
    as_int = wire.send(svc, mavlink.MAVLink_mission_request_int_message(1, 1, 0, MISSION))
    assert kinds(as_int) == ["MISSION_ITEM_INT"] and as_int[0].x == 125000
    assert as_int[0].current == 1
    as_float = wire.send(svc, mavlink.MAVLink_mission_request_message(1, 1, 1, MISSION))
    assert kinds(as_float) == ["MISSION_ITEM"] and as_float[0].x == pytest.approx(-3.0)
    assert math.isnan(as_float[0].param4)
    beyond = wire.send(svc, mavlink.MAVLink_mission_request_int_message(1, 1, 2, MISSION))
    assert ack_of(beyond) == mavlink.MAV_MISSION_INVALID_SEQUENCE


def test_float_uploads_download_as_int_in_the_integer_form():
    svc, wire = service(), Wire()
    wire.send(svc, count(1))
    lat_lon = RawMissionItem(0, mavlink.MAV_FRAME_GLOBAL, 16, 0, 0, 0, 0, 47.5, 8.25, -10, 1, False)
    wire.send(svc, item(lat_lon, as_int=False))
    got = wire.send(svc, mavlink.MAVLink_mission_request_int_message(1, 1, 0, MISSION))
    assert (got[0].x, got[0].y) == (475000000, 82500000)


def test_clear_and_count_zero_empty_the_mission():
    svc, wire = service(), Wire()
    upload(svc, wire, [waypoint(0)])
    assert ack_of(wire.send(svc, count(0))) == mavlink.MAV_MISSION_ACCEPTED
    assert svc.items == () and svc.state == mavlink.MISSION_STATE_NO_MISSION
    upload(svc, wire, [waypoint(0)])
    clear = mavlink.MAVLink_mission_clear_all_message(1, 1, MISSION)
    assert ack_of(wire.send(svc, clear)) == mavlink.MAV_MISSION_ACCEPTED
    assert svc.items == ()


def test_other_mission_types_are_unsupported_or_empty():
    svc, wire = service(), Wire()
    upload(svc, wire, [waypoint(0)])
    assert ack_of(wire.send(svc, count(3, FENCE))) == mavlink.MAV_MISSION_UNSUPPORTED
    listed = wire.send(svc, mavlink.MAVLink_mission_request_list_message(1, 1, FENCE))
    assert listed[0].count == 0 and listed[0].mission_type == FENCE
    assert len(svc.items) == 1


def test_messages_for_another_vehicle_are_ignored():
    svc, wire = service(), Wire()
    assert wire.send(svc, count(2, target=7)) == []
    other_component = mavlink.MAVLink_mission_count_message(1, 42, 2, MISSION)
    assert wire.send(svc, other_component) == []
    assert not svc.uploading


def test_a_second_ground_station_is_denied_during_an_upload():
    svc, first, second = service(), Wire(255), Wire(254)
    first.send(svc, count(2))
    assert ack_of(second.send(svc, count(1))) == mavlink.MAV_MISSION_DENIED
    assert svc.uploading


def ack(result: int, mission_type: int = MISSION):
    """The MISSION_ACK a ground station sends the vehicle."""
    return mavlink.MAVLink_mission_ack_message(1, 1, result, mission_type)


def clear_all(mission_type: int = MISSION):
    return mavlink.MAVLink_mission_clear_all_message(1, 1, mission_type)


def assert_upload_over(svc: MissionService, wire: Wire, item_left: RawMissionItem, now: float):
    """No upload goes on: a late item gets no answer, and no timer asks for anything."""
    assert not svc.uploading
    assert wire.send(svc, item(item_left), now) == []
    assert wire.back(svc.tick(now + 10 * ITEM_TIMEOUT_S * ITEM_RETRIES)) == []


def test_an_error_ack_from_the_ground_station_cancels_its_upload():
    """A ground station gives up (its user cancelled) with an error MISSION_ACK: the vehicle
    stops asking and keeps the old mission; other stations' ACKs and an ACCEPTED one do not."""
    svc, wire, other = service(), Wire(255), Wire(254)
    old = [waypoint(0, 1.0)]
    upload(svc, wire, old)
    wire.send(svc, count(3), now=1.0)
    wire.send(svc, item(waypoint(0)), now=1.0)
    assert other.send(svc, ack(mavlink.MAV_MISSION_OPERATION_CANCELLED), now=1.0) == []
    assert wire.send(svc, ack(mavlink.MAV_MISSION_ACCEPTED), now=1.0) == []
    assert wire.send(svc, ack(mavlink.MAV_MISSION_OPERATION_CANCELLED, FENCE), now=1.0) == []
    assert svc.uploading  # none of those was this upload's cancellation
    assert wire.send(svc, ack(mavlink.MAV_MISSION_OPERATION_CANCELLED), now=1.0) == []
    assert_upload_over(svc, wire, waypoint(1), now=1.0)
    assert same_items(svc.items, old)


def test_a_new_count_mid_upload_starts_the_upload_again_with_the_new_items():
    svc, wire = service(), Wire()
    first = [waypoint(i, north_m=1.0) for i in range(3)]
    wire.send(svc, count(3))
    wire.send(svc, item(first[0]))
    wire.send(svc, item(first[1]))
    second = [waypoint(i, north_m=50.0) for i in range(2)]
    answers = upload(svc, wire, second)  # from item 0 again: the first two are gone
    assert ack_of(answers) == mavlink.MAV_MISSION_ACCEPTED
    assert same_items(svc.items, second)


@pytest.mark.parametrize("seq", [2, 3, 999])
def test_an_item_at_or_beyond_the_count_is_an_invalid_sequence_and_not_stored(seq):
    svc, wire = service(), Wire()
    wire.send(svc, count(2))
    answers = wire.send(svc, item(waypoint(seq, north_m=9.0)))
    assert ack_of(answers) == mavlink.MAV_MISSION_INVALID_SEQUENCE and svc.uploading
    items = [waypoint(0), waypoint(1)]
    wire.send(svc, item(items[0]))
    assert ack_of(wire.send(svc, item(items[1]))) == mavlink.MAV_MISSION_ACCEPTED
    assert same_items(svc.items, items)


def test_only_the_item_asked_for_keeps_an_upload_alive():
    """Items beyond the count, early items and duplicates do not restart the item timer: the
    upload times out on schedule, and another ground station may then upload."""
    svc, wire, other = service(), Wire(255), Wire(254)
    wire.send(svc, count(3))
    t, cancelled = 0.0, []
    for _ in range(ITEM_RETRIES + 1):
        t += ITEM_TIMEOUT_S
        for stray in (waypoint(3), waypoint(500), waypoint(2)):
            wire.send(svc, item(stray), t)
        cancelled += [m for m in wire.back(svc.tick(t)) if m.get_type() == "MISSION_ACK"]
    assert [m.type for m in cancelled] == [mavlink.MAV_MISSION_OPERATION_CANCELLED]
    assert not svc.uploading
    assert kinds(other.send(svc, count(1), t)) == ["MISSION_REQUEST_INT"]


def test_another_stations_clear_all_is_refused_during_an_upload():
    """As ArduPilot's MissionItemProtocol refuses a clear while it receives: the upload goes on
    and the mission stays; the clear is DENIED to its sender, with the reason."""
    svc, wire, other = service(), Wire(255), Wire(254)
    old = [waypoint(0, 1.0)]
    upload(svc, wire, old)
    wire.send(svc, count(2), now=1.0)
    refused = other.send(svc, clear_all(), now=1.0)
    assert ack_of(refused) == mavlink.MAV_MISSION_DENIED and refused[-1].target_system == 254
    assert "upload" in refused[0].text
    assert svc.uploading and same_items(svc.items, old)
    new = [waypoint(0, 5.0), waypoint(1, 6.0)]
    wire.send(svc, item(new[0]), now=1.0)
    assert ack_of(wire.send(svc, item(new[1]), now=1.0)) == mavlink.MAV_MISSION_ACCEPTED
    assert same_items(svc.items, new)
    assert ack_of(other.send(svc, clear_all(), now=1.0)) == mavlink.MAV_MISSION_ACCEPTED
    assert svc.items == ()


def test_an_abandoned_upload_is_said_on_the_vehicles_warning_lines():
    """The lines the autopilot prints as ``autopilot: warning: ...``."""
    v = Onboard.build(load_vehicle("auv"))
    Wire().send(v.missions, count(2))
    for k in range(ITEM_RETRIES + 1):
        v.missions.tick((k + 1) * ITEM_TIMEOUT_S)
    assert v.log == ["warning: mission upload abandoned: no item 0 from (255, 190)"]


def test_clear_all_during_an_upload_ends_it_and_empties_the_mission():
    changes = []
    svc, wire = service(on_change=changes.append), Wire()
    upload(svc, wire, [waypoint(0)])
    wire.send(svc, count(3), now=1.0)
    wire.send(svc, item(waypoint(0)), now=1.0)
    assert ack_of(wire.send(svc, clear_all(), now=1.0)) == mavlink.MAV_MISSION_ACCEPTED
    assert svc.items == () and changes[-1] == ()
    assert svc.state == mavlink.MISSION_STATE_NO_MISSION
    assert_upload_over(svc, wire, waypoint(1), now=1.0)


def test_mission_type_all_clears_the_mission_and_is_no_upload():
    """MAV_MISSION_TYPE_ALL is for MISSION_CLEAR_ALL only: it clears the mission (this vehicle's
    only type); an upload of type ALL is unsupported; clearing the fence keeps the mission."""
    svc, wire = service(), Wire()
    mission = [waypoint(0), waypoint(1)]
    upload(svc, wire, mission)
    assert ack_of(wire.send(svc, count(2, ALL))) == mavlink.MAV_MISSION_UNSUPPORTED
    assert not svc.uploading and same_items(svc.items, mission)
    fence = wire.send(svc, clear_all(FENCE))
    assert ack_of(fence) == mavlink.MAV_MISSION_ACCEPTED and fence[0].mission_type == FENCE
    assert same_items(svc.items, mission)
    cleared = wire.send(svc, clear_all(ALL))
    assert ack_of(cleared) == mavlink.MAV_MISSION_ACCEPTED and cleared[0].mission_type == ALL
    assert svc.items == ()


def test_too_many_items_is_no_space():
    svc = service(max_items=5)
    assert ack_of(Wire().send(svc, count(6))) == mavlink.MAV_MISSION_NO_SPACE


def test_set_current_and_mission_current():
    jumps = []
    svc, wire = service(on_set_current=lambda seq, reset: jumps.append(seq)), Wire()
    upload(svc, wire, [waypoint(i) for i in range(3)])
    answers = wire.send(svc, mavlink.MAVLink_mission_set_current_message(1, 1, 2))
    assert kinds(answers) == ["MISSION_CURRENT"] and answers[0].seq == 2 and answers[0].total == 3
    assert jumps == [2] and svc.current == 2
    refused = wire.send(svc, mavlink.MAVLink_mission_set_current_message(1, 1, 9))
    assert kinds(refused) == ["STATUSTEXT", "MISSION_CURRENT"] and refused[1].seq == 2
    assert jumps == [2]


def test_long_statustext_is_chunked_and_reassembles():
    text = "x" * 60 + "y" * 60
    chunks = Wire().back(statustext(text))
    assert len(chunks) == 3 and len({c.id for c in chunks}) == 1 and chunks[0].id != 0
    assert "".join(c.text for c in sorted(chunks, key=lambda c: c.chunk_seq)) == text
    assert [c.id for c in Wire().back(statustext("short"))] == [0]


def test_xy_scale_per_frame():
    assert xy_scale(mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT) == 1e7
    assert xy_scale(mavlink.MAV_FRAME_LOCAL_NED) == 1e4
    assert xy_scale(mavlink.MAV_FRAME_MISSION) == 1.0


# --- any message sequence -------------------------------------------------------------------

LIMITS, ORIGIN = MissionLimits(), GeoOrigin()
FLOAT32_MAX = 3.4028234663852886e38
absurd = st.one_of(
    st.floats(width=32),
    st.sampled_from([0.0, -0.0, -1.0, 1e9, -1e9, FLOAT32_MAX, math.nan, math.inf]),
)
"""Float fields as the wire carries them (float32): what arrives is what was drawn."""


def flyable(items) -> bool:
    try:
        interpret(list(items), ORIGIN, LIMITS)
    except MissionError:
        return False
    return True


E_LOCAL, E_WP, E_SPEED, E_YAW = (
    mavlink.MAV_FRAME_LOCAL_NED,
    mavlink.MAV_CMD_NAV_WAYPOINT,
    mavlink.MAV_CMD_DO_CHANGE_SPEED,
    mavlink.MAV_CMD_CONDITION_YAW,
)
sane_fields = (
    st.just(E_LOCAL),
    st.sampled_from([E_WP, E_WP, E_SPEED, E_YAW]),
    *[st.floats(0.0, 1.0, width=32)] * 4,
    *[st.integers(-500_000, 500_000)] * 2,
    st.floats(0.0, 50.0, width=32),
)
"""frame, command, param1-4, x, y, z of an item the vehicle can fly."""
absurd_fields = (
    st.sampled_from([mavlink.MAV_FRAME_BODY_NED, mavlink.MAV_FRAME_GLOBAL_INT, 99]),
    st.sampled_from([mavlink.MAV_CMD_NAV_LAND, 4242]),
    *[absurd] * 4,
    *[st.sampled_from([2**31 - 1, -(2**31)])] * 2,
    absurd,
)
"""The same fields, each of a kind that may make the item unflyable."""


@st.composite
def uploads(draw):
    """A whole upload of 1-4 items, sent in any order; an item in four has one field drawn
    absurd, so that about half the uploads can be flown."""
    items = []
    for seq in range(draw(st.integers(1, 4))):
        fields = [draw(f) for f in sane_fields]
        if draw(st.integers(0, 3)) == 0:
            k = draw(st.integers(0, len(fields) - 1))
            fields[k] = draw(absurd_fields[k])
        items.append(RawMissionItem(seq, *fields))
    return ("upload", items, draw(st.permutations(range(len(items)))))


def _int_field(v: float) -> int:
    return int(v) if math.isfinite(v) and abs(v) < 2e9 else 0


def noise_message(kind, seq, command, p1, p2, x, y, z):
    """One mission-protocol message of the kind drawn, with the drawn (absurd) fields."""
    if kind == "count":
        return count(seq % 12)
    if kind == "item":
        return mavlink.MAVLink_mission_item_int_message(
            1, 1, seq % 12, mavlink.MAV_FRAME_LOCAL_NED, command, 0, 1, p1, p2, 0.0, 0.0,
            _int_field(x), _int_field(y), z,
        )  # fmt: skip
    if kind == "request":
        return mavlink.MAVLink_mission_request_int_message(1, 1, seq, MISSION)
    if kind == "clear":
        return clear_all()
    if kind == "ack":
        return ack(seq % 16)
    return mavlink.MAVLink_mission_request_list_message(1, 1, MISSION)


noises = st.tuples(
    st.just("noise"),
    st.tuples(
        st.sampled_from(["count", "item", "request", "clear", "ack", "list"]),
        st.integers(0, 40),
        st.integers(0, 65_535),
        absurd,
        absurd,
        absurd,
        absurd,
        absurd,
    ),
)


def test_any_message_sequence_leaves_the_uploaded_mission_if_flyable_or_the_old_one():
    """Whole uploads (accepted exactly when the core can fly them, else the old mission stays)
    between stray messages of every kind with absurd fields. Counted: a good share of the
    generated cases stores a mission and a good share is refused, so both assertions run."""
    seen = Counter()

    @settings(max_examples=200, deadline=None)
    @given(st.lists(st.one_of(uploads(), noises), min_size=1, max_size=8))
    def check(steps):
        seen["cases"] += 1
        svc, wire, now = (
            service(validate=lambda items: interpret(items, ORIGIN, LIMITS)),
            Wire(),
            0.0,
        )
        for step in steps:
            if step[0] == "upload":
                _, items, order = step
                before = svc.items
                answers = wire.send(svc, count(len(items)), now)
                for seq in order:
                    answers = wire.send(svc, item(items[seq]), now)
                if flyable(items):
                    assert ack_of(answers) == mavlink.MAV_MISSION_ACCEPTED
                    assert same_items(svc.items, items)
                    seen["stored"] += 1
                else:
                    assert ack_of(answers) != mavlink.MAV_MISSION_ACCEPTED
                    assert same_items(svc.items, before)
                    seen["refused"] += 1
            else:
                wire.send(svc, noise_message(*step[1]), now)
            wire.back(svc.tick(now))
            now += 0.1
            assert flyable(svc.items)  # whatever is stored, the vehicle can fly

    check()
    assert seen["stored"] >= seen["cases"] // 4, seen
    assert seen["refused"] >= seen["cases"] // 4, seen
