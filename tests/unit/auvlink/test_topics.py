"""Bus records: JSON round trips, null for non-finite floats, schemas derived from the fields."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from auvlink.topics import (
    BY_TOPIC,
    RECORD_TYPES,
    ControlCommand,
    PoseInFrame,
    SimTruth,
    TopicError,
    VehicleStatus,
    parse_key,
    record_type_for_key,
    topic_key,
    validate,
)
from tests.support.records import sample


def same(a, b) -> bool:
    """Equality where NaN equals NaN (dataclass == compares NaN as unequal)."""
    return json.loads(a.to_json()) == json.loads(b.to_json())


@pytest.mark.parametrize("record_type", RECORD_TYPES, ids=lambda r: r.__name__)
def test_round_trip_with_non_finite_floats_as_null(record_type):
    record = sample(record_type)
    text = record.to_json()
    assert "NaN" not in text and "Infinity" not in text
    data = json.loads(text)
    assert validate(data, record_type.json_schema()) == []
    back = record_type.from_json(text)
    assert type(back) is record_type and same(back, record)


def test_nan_becomes_null_and_comes_back_as_nan():
    text = sample(SimTruth).to_json()
    data = json.loads(text)
    assert data["y"] is None and data["u"] is None and data["w"] is None
    assert list(data)[0] == "t"  # the recorder reads t without a parse
    back = SimTruth.from_json(text)
    assert math.isnan(back.y) and math.isnan(back.u) and back.x == 1.0


def test_numpy_values_serialise_like_python_ones():
    record = ControlCommand(
        np.float64(1.0), np.float32(2.0), np.float64("nan"), 3, np.int64(4),
        np.array([0.5, np.nan]), np.bool_(True),
    )  # fmt: skip
    data = json.loads(record.to_json())
    assert data == {
        "t": 1.0, "X": 2.0, "Y": None, "Z": 3, "N": 4,
        "thrust": [0.5, None], "saturated": True,
    }  # fmt: skip
    assert validate(data, ControlCommand.json_schema()) == []


def test_array_fields_round_trip_as_tuples():
    back = ControlCommand.from_json(sample(ControlCommand).to_json())
    assert back.thrust[:2] == (0.5, -1.0) and math.isnan(back.thrust[2])
    assert back.saturated is True


@pytest.mark.parametrize("record_type", RECORD_TYPES, ids=lambda r: r.__name__)
def test_schema_lists_exactly_the_dataclass_fields(record_type):
    schema = record_type.json_schema()
    names = [f.name for f in dataclasses.fields(record_type)]
    assert list(schema["properties"]) == names
    assert schema["required"] == names
    assert schema["additionalProperties"] is False
    assert all("description" in p for p in schema["properties"].values())
    assert json.loads(record_type.schema_bytes()) == schema


def test_schema_types_follow_the_field_types():
    props = VehicleStatus.json_schema()["properties"]
    assert props["t"]["type"] == ["number", "null"]
    assert props["mode"]["type"] == "string"
    assert props["mode_number"]["type"] == "integer"
    assert props["armed"]["type"] == "boolean"
    assert props["failed_thrusters"]["items"] == {"type": "string"}
    thrust = ControlCommand.json_schema()["properties"]["thrust"]
    assert thrust == {
        "type": "array",
        "items": {"type": ["number", "null"]},
        "description": thrust["description"],
    }


def test_pose_schema_is_foxgloves_pose_in_frame():
    schema = PoseInFrame.json_schema()
    assert PoseInFrame.SCHEMA_NAME == "foxglove.PoseInFrame"
    assert set(schema["properties"]) == {"timestamp", "frame_id", "pose"}
    assert set(schema["properties"]["timestamp"]["properties"]) == {"sec", "nsec"}
    pose = schema["properties"]["pose"]["properties"]
    assert set(pose["position"]["properties"]) == {"x", "y", "z"}
    assert set(pose["orientation"]["properties"]) == {"x", "y", "z", "w"}


def test_pose_from_ned_is_enu_for_display():
    p = PoseInFrame.from_ned(12.75, 1.0, 2.0, 3.0, 0.0)  # heading north
    assert (p.timestamp.sec, p.timestamp.nsec) == (12, 750_000_000)
    assert p.t == pytest.approx(12.75)
    assert (p.pose.position.x, p.pose.position.y, p.pose.position.z) == (2.0, 1.0, -3.0)
    q = p.pose.orientation
    # north is +90 deg about ENU z
    assert (q.z, q.w) == pytest.approx((math.sin(math.pi / 4), math.cos(math.pi / 4)))
    east = PoseInFrame.from_ned(0.0, 0.0, 0.0, 0.0, math.pi / 2).pose.orientation
    assert (east.z, east.w) == pytest.approx((0.0, 1.0))


@pytest.mark.parametrize(
    ("payload", "needle"),
    [
        ('{"t":1}', "missing field 'x'"),
        (sample(SimTruth).to_json().replace('"x":1.0', '"x":"1"'), "$.x: expected number"),
        (sample(SimTruth).to_json().replace('{"t"', '{"extra":1,"t"'), "unknown field 'extra'"),
        ("[1, 2]", "expected object"),
        ("not json", "not JSON"),
        (sample(SimTruth).to_json().replace('"x":1.0', '"x":true'), "$.x: expected number"),
    ],
)
def test_bad_payloads_are_refused_with_one_clear_line(payload, needle):
    with pytest.raises(TopicError) as info:
        SimTruth.from_json(payload)
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_bool_is_not_an_integer_and_int_is_not_a_bool():
    good = json.loads(sample(VehicleStatus).to_json())
    assert validate({**good, "mode_number": True}, VehicleStatus.json_schema())
    assert validate({**good, "armed": 1}, VehicleStatus.json_schema())
    assert validate({**good, "t": 5}, VehicleStatus.json_schema()) == []  # ints are numbers


def test_keys():
    assert SimTruth.key(1) == "auv/1/sim/truth"
    assert PoseInFrame.key(7) == "auv/7/viz/pose"
    assert {r.key(1) for r in RECORD_TYPES} >= {
        "auv/1/sim/truth",
        "auv/1/nav/estimate",
        "auv/1/control/setpoint",
        "auv/1/control/disturbance",
        "auv/1/control/command",
        "auv/1/status",
    }
    assert parse_key("auv/12/control/command") == (12, "control/command")
    assert parse_key("auv/x/status") is None and parse_key("rov/1/status") is None
    assert record_type_for_key("auv/3/status") is VehicleStatus
    assert record_type_for_key("auv/3/something/else") is None
    assert len(BY_TOPIC) == len(RECORD_TYPES)
    assert len({r.SCHEMA_NAME for r in RECORD_TYPES}) == len(RECORD_TYPES)


@pytest.mark.parametrize("sysid", [0, 256, -1, True, "1"])
def test_bad_sysid_is_refused(sysid):
    with pytest.raises(ValueError):
        topic_key(sysid, "status")
