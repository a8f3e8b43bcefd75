"""The parameter service, driven with real MAVLink 2 bytes: a ground station's MAVLink object
packs each request, the vehicle's parses it, and the answers travel back the same way."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.param_service import INT32, ParamService, mav_type
from auvlink.vehicle import load_vehicle


class Wire:
    """Both ends of a link as bytes: GCS 255/190 <-> vehicle 1/1."""

    def __init__(self) -> None:
        self.gcs = mavlink.MAVLink(None, 255, 190)
        self.vehicle = mavlink.MAVLink(None, 1, 1)

    def to_vehicle(self, msg):
        return self.vehicle.parse_buffer(msg.pack(self.gcs))[0]

    def to_gcs(self, messages):
        return [self.gcs.parse_buffer(m.pack(self.vehicle))[0] for m in messages]

    def ask(self, service: ParamService, msg, now: float = 0.0):
        return self.to_gcs(service.handle(self.to_vehicle(msg), now))


def param_set(name: str, value: float, target: int = 1, kind: int = mavlink.MAV_PARAM_TYPE_REAL32):
    return mavlink.MAVLink_param_set_message(target, 1, name.encode(), value, kind)


def values(answers, name):
    return [m.param_value for m in answers if m.get_type() == "PARAM_VALUE" and m.param_id == name]


def texts(answers):
    return [m.text for m in answers if m.get_type() == "STATUSTEXT"]


@pytest.fixture
def onboard():
    return Onboard.build(load_vehicle("auv"))


@pytest.fixture
def service(onboard):
    return onboard.params


def test_the_vehicle_has_its_gains_and_failsafes_as_parameters(service):
    names = [s.name for s in service.specs]
    for axis in ("X", "Y", "Z", "PSI"):
        for gain in ("WC", "W0", "B0"):
            assert f"ADRC_{axis}_{gain}" in names
    assert {"FS_NAV_TIMEOUT", "FS_GCS_TIMEOUT", "FS_GCS_ENABLE", "MIS_END_ACTION"} <= set(names)
    assert len(set(names)) == len(names)


def test_a_set_reaches_the_object_that_reads_the_parameter(onboard, service):
    """Each parameter is its owner's: the gain retunes the axis, the action the failsafe."""
    wire = Wire()
    wire.ask(service, param_set("ADRC_Z_W0", 14.0))
    assert onboard.controller.axes["z"].gains.w0 == 14.0
    wire.ask(service, param_set("FS_GCS_ENABLE", 3, kind=INT32))
    assert int(onboard.failsafes.gcs_action) == 3
    wire.ask(service, param_set("MIS_END_ACTION", 1, kind=INT32))
    assert onboard.commander.surface_at_end


def slow_onboard():
    """A vehicle controlled at 10 Hz, where a large wc makes the sampled loop unstable."""
    return Onboard.build(load_vehicle("auv"), rate_hz=10.0)


def test_a_gain_the_loop_cannot_fly_is_refused_by_the_axis():
    """wc = 40 rad/s is within the declared range but unstable at 10 Hz: the axis says no."""
    onboard = slow_onboard()
    service = onboard.params
    answers = Wire().ask(service, param_set("ADRC_X_WC", 40.0))
    assert service.get("ADRC_X_WC") == 2.0 and onboard.controller.axes["x"].gains.wc == 2.0
    assert any("unstable" in t for t in texts(answers))


def test_stored_values_are_taken_one_by_one_and_refusals_keep_the_default():
    onboard = slow_onboard()
    service = onboard.params
    warnings = service.load({"ADRC_X_WC": 3.0, "ADRC_Y_WC": 40.0, "GONE": 1.0, "FS_GCS_ENABLE": 9})
    assert service.get("ADRC_X_WC") == 3.0 and onboard.controller.axes["x"].gains.wc == 3.0
    assert service.get("ADRC_Y_WC") == 2.0 and service.get("FS_GCS_ENABLE") == 1
    assert len(warnings) == 3 and any("GONE" in w for w in warnings)
    assert service.stored_values() == {"ADRC_X_WC": 3.0}


def test_every_change_hands_the_non_default_values_to_be_kept():
    kept = []
    service = Onboard.build(load_vehicle("auv"), on_params_stored=kept.append).params
    service.set("ADRC_PSI_W0", 25.0)
    service.set("FS_GCS_ENABLE", 3)
    assert kept[-1] == {"ADRC_PSI_W0": 25.0, "FS_GCS_ENABLE": 3}
    Wire().ask(service, param_set("ADRC_PSI_W0", math.nan))
    assert len(kept) == 2  # a refused value changes nothing, so nothing new to keep


def test_accepted_set_answers_new_value_and_retunes(service):
    wire = Wire()
    seen = []
    service.on_change("ADRC_Z_WC", lambda name, value: seen.append((name, value)))
    answers = wire.ask(service, param_set("ADRC_Z_WC", 0.1))
    assert values(answers, "ADRC_Z_WC") == [pytest.approx(0.1, rel=1e-7)]
    assert service.get("ADRC_Z_WC") == 0.1  # float32 on the wire, shortest decimal inside
    assert seen == [("ADRC_Z_WC", 0.1)]
    assert answers[0].param_index == [s.name for s in service.specs].index("ADRC_Z_WC")
    assert answers[0].param_count == len(service.specs)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1e6, -1.0, 0.0])
def test_bad_values_are_answered_with_the_old_value(service, bad):
    wire = Wire()
    old = service.get("ADRC_X_WC")
    answers = wire.ask(service, param_set("ADRC_X_WC", bad))
    assert values(answers, "ADRC_X_WC") == [pytest.approx(old)]
    assert service.get("ADRC_X_WC") == old
    assert any("ADRC_X_WC" in t for t in texts(answers))


def test_integer_parameter_takes_integers_only(service):
    wire = Wire()
    answers = wire.ask(service, param_set("FS_GCS_ENABLE", 2.0, kind=INT32))
    assert values(answers, "FS_GCS_ENABLE") == [2.0]
    assert service.get("FS_GCS_ENABLE") == 2 and isinstance(service.get("FS_GCS_ENABLE"), int)
    answers = wire.ask(service, param_set("FS_GCS_ENABLE", 2.5, kind=INT32))
    assert values(answers, "FS_GCS_ENABLE") == [2.0]
    assert answers[-1].param_type == INT32


def _bits_as_float(n: int) -> float:
    return struct.unpack("<f", struct.pack("<i", n))[0]


def test_an_integer_set_bytewise_as_mavsdk_does_is_read_as_its_bits_and_answered_so(service):
    """MAVSDK takes this vehicle for PX4 and sends an integer's bits in the float (3 is
    4.2e-45): it could not set FS_GCS_ENABLE at all ("4.2039e-45 is not an integer")."""
    wire = Wire()
    answers = wire.ask(service, param_set("FS_GCS_ENABLE", _bits_as_float(3), kind=INT32))
    assert service.get("FS_GCS_ENABLE") == 3
    assert values(answers, "FS_GCS_ENABLE") == [pytest.approx(_bits_as_float(3), rel=1e-6)]
    refused = wire.ask(service, param_set("FS_GCS_ENABLE", _bits_as_float(9), kind=INT32))
    assert service.get("FS_GCS_ENABLE") == 3 and any("out of range" in t for t in texts(refused))
    c_cast = wire.ask(service, param_set("FS_GCS_ENABLE", 2.0, kind=INT32))  # MAVProxy, QGC
    assert service.get("FS_GCS_ENABLE") == 2 and values(c_cast, "FS_GCS_ENABLE") == [2.0]


def test_unknown_name_and_foreign_target(service):
    wire = Wire()
    before = service.values()
    answers = wire.ask(service, param_set("NO_SUCH_PARAM", 1.0))
    assert values(answers, "NO_SUCH_PARAM") == []
    assert texts(answers) == ["Unknown parameter NO_SUCH_PARAM"]
    assert wire.ask(service, param_set("ADRC_X_WC", 3.0, target=2)) == []
    assert service.values() == before


def test_a_callback_can_refuse_a_value(service):
    wire = Wire()
    calls = []

    def retune(name, value):
        calls.append(value)
        if value > 10:
            raise ValueError("unstable at this control rate")

    service.on_change("ADRC_Y_WC", retune)
    old = service.get("ADRC_Y_WC")
    answers = wire.ask(service, param_set("ADRC_Y_WC", 20.0))
    assert values(answers, "ADRC_Y_WC") == [pytest.approx(old)]
    assert "unstable" in texts(answers)[0]
    assert service.get("ADRC_Y_WC") == old


def test_read_by_name_and_index(service):
    wire = Wire()
    by_name = wire.ask(
        service, mavlink.MAVLink_param_request_read_message(1, 1, b"FS_GCS_TIMEOUT", -1)
    )
    assert values(by_name, "FS_GCS_TIMEOUT") == [service.get("FS_GCS_TIMEOUT")]
    by_index = wire.ask(service, mavlink.MAVLink_param_request_read_message(1, 1, b"", 3))
    assert by_index[0].param_id == service.specs[3].name and by_index[0].param_index == 3
    missing = wire.ask(service, mavlink.MAVLink_param_request_read_message(1, 1, b"", 999))
    assert [m.get_type() for m in missing] == ["STATUSTEXT"]


def test_list_is_streamed_a_few_per_tick(service):
    wire = Wire()
    assert wire.ask(service, mavlink.MAVLink_param_request_list_message(1, 1)) == []
    got, now, batches = [], 0.0, 0
    while service.streaming:
        batch = wire.to_gcs(service.tick(now))
        assert len(batch) <= service.per_tick
        assert service.tick(now) == []  # never two batches within one interval
        got += batch
        batches += 1
        now += service.interval
    assert [m.param_index for m in got] == list(range(len(service.specs)))
    assert batches == math.ceil(len(service.specs) / service.per_tick)
    assert {m.param_count for m in got} == {len(service.specs)}


AUV = load_vehicle("auv")
absurd = st.one_of(
    st.floats(width=32),
    st.sampled_from([0.0, -0.0, -1.0, 1e9, -1e9, 3.4028234663852886e38, math.nan, math.inf]),
)
"""Values as PARAM_SET carries them (float32), the absurd ones often."""


@settings(max_examples=300, deadline=None)
@given(st.sampled_from([s.name for s in Onboard.build(AUV).params.specs]), absurd)
def test_a_parameter_never_leaves_its_range(name, value):
    service = Onboard.build(AUV).params
    spec = next(s for s in service.specs if s.name == name)
    old = service.get(name)
    reply = Wire().ask(service, param_set(name, value, kind=mav_type(spec)))
    assert values(reply, name)  # always answered
    new = service.get(name)
    assert spec.min <= new <= spec.max
    f32 = np.float32
    if not (math.isfinite(value) and f32(spec.min) <= f32(value) <= f32(spec.max)):
        assert new == old


@pytest.mark.parametrize("bound", ["min", "max"])
def test_every_declared_bound_sent_as_float32_is_taken(bound):
    """A ground station sends the documented bound as float32 (1.1 arrives as 1.10000002):
    it is accepted, and the bound itself is stored. At 500 Hz every owner can fly every
    bound (at 100 Hz an observer bandwidth of 500 rad/s is beyond the sample rate)."""
    onboard = Onboard.build(AUV, rate_hz=500.0)
    service = onboard.params
    wire = Wire()
    for spec in service.specs:
        value = getattr(spec, bound)
        sent = float(np.float32(value))
        answers = wire.ask(service, param_set(spec.name, sent, kind=mav_type(spec)))
        assert texts(answers) == [], (spec.name, sent)
        assert service.get(spec.name) == value, spec.name
        assert values(answers, spec.name) == [pytest.approx(value, rel=1e-7)]
