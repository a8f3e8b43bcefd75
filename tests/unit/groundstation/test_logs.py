"""Log review on real MCAP files, in process: known synthetic runs and damaged files (the
`groundstation log` commands on the same files: tests/process/test_log_commands.py)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import re

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

import groundstation.logreview.reader as reader_module
from auvlink.topics import ControlSetpoint, SimTruth, VehicleStatus
from groundstation.logreview.compare import align_at_arming
from groundstation.logreview.export import export_log
from groundstation.logreview.reader import LogError, read_log
from groundstation.logreview.recover import recover
from groundstation.logreview.summary import summarize
from groundstation.logreview.synthetic import ERROR_TAU_S, INITIAL_ERROR
from groundstation.recorder import TopicChannels, publish_time_ns
from tests.support.logs import DURATION, RATE, TOPICS, N, cut_copy, write_odd_types


def chunk_spans(path) -> list[tuple[int, int]]:
    with open(path, "rb") as f:
        f.read(8)
        return reader_module._scan(f, path.stat().st_size).spans


def test_summary_of_a_known_run(synthetic_log):
    s = summarize(synthetic_log)
    assert s.finished and s.problems == [] and s.messages == TOPICS * N
    assert s.duration_s == pytest.approx(DURATION - 1 / RATE)
    counts = {ts.key: ts.count for ts in s.topics}
    assert counts["auv/1/sim/truth"] == N and counts["auv/1/extra/unknown"] == N
    for ts in s.topics:
        assert ts.rate_hz == pytest.approx(RATE) and ts.gaps == 0
        assert ts.max_gap_s == pytest.approx(1 / RATE)

    tables = {t.name: {a.axis: a for a in t.axes} for t in s.errors}
    tracking = tables["tracking (setpoint - truth)"]
    armed_at = 0.05 * DURATION  # the synthetic run arms after MANUAL
    for axis, e0 in zip(("x", "y", "z", "psi"), INITIAL_ERROR, strict=True):
        tolerance = 0.1 if axis != "psi" else math.radians(2)
        expected = max(0.0, ERROR_TAU_S * math.log(abs(e0) / tolerance) - armed_at)
        assert tracking[axis].settling_s == pytest.approx(expected, abs=0.02)
        assert tracking[axis].max == pytest.approx(
            abs(e0) * math.exp(-armed_at / ERROR_TAU_S), rel=1e-3
        )
        assert tracking[axis].samples == N - int(armed_at * RATE)
    estimation = tables["estimation (estimate - truth)"]
    for axis in ("x", "y", "z", "psi"):
        assert estimation[axis].rms == pytest.approx(0.005, rel=0.1)
    assert estimation["x"].samples == estimation["y"].samples - int(RATE)  # 1 s dropout

    assert s.effort is not None
    assert s.effort.force_max["X"] == pytest.approx(200.0, rel=1e-3)
    assert 0.0 < s.effort.saturated_fraction < 1.0
    log = read_log(synthetic_log, {"control/command"})
    sat = np.abs(log.topic("control/command").columns["thrust"]).max(axis=1) > 0.95
    assert s.effort.saturated_fraction == pytest.approx(sat.mean(), abs=2 / N)

    events = [(round(e.t, 2), e.text) for e in s.events]
    assert events[:5] == [
        (0.0, "mode MANUAL"),
        (3.0, "mode MANUAL -> POSHOLD"),
        (3.0, "armed"),
        (6.0, "mode POSHOLD -> AUTO"),
        (6.0, "mission item 0"),
    ]
    assert [text for _, text in events[5:]] == [
        "mission item 1",
        "mission item 2",
        "mission item 3",
        "mode AUTO -> SURFACE",
    ]
    assert s.timing.p99_max_ms == pytest.approx(10.4) and s.timing.overruns == 0


def test_samples_are_matched_by_time_not_by_position(tmp_path):
    """Truth at 200 Hz, setpoint at 100 Hz written out of order: error is still exact."""
    path = tmp_path / "mixed.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        channels = TopicChannels(w)
        rows = [(SimTruth(k / 200, k / 200 - 0.25, 0, 0, 0, 0, 0, 0, 0), k) for k in range(400)]
        rows += [(ControlSetpoint(k / 100, k / 100, *[0.0] * 11), 2 * k) for k in range(200)]
        rows += [(VehicleStatus(0.0, "AUTO", 3, True, 0, "", 10, 10, 0), 0)]
        for record, order in sorted(rows, key=lambda r: (-r[1], r[0].TOPIC)):
            data = record.to_json().encode()
            w.add_message(channels.channel_id(record.key(1)), order, data, publish_time_ns(data, 0))
        w.finish()
    s = summarize(path)
    tracking = {a.axis: a for a in s.errors[0].axes}
    assert tracking["x"].samples == 200
    assert tracking["x"].rms == pytest.approx(0.25) and tracking["x"].max == pytest.approx(0.25)
    assert tracking["y"].rms == 0.0


def test_a_killed_file_is_read_as_far_as_it_goes_and_recovered(synthetic_log, tmp_path):
    cut = cut_copy(synthetic_log, tmp_path / "cut.mcap", 0.6)
    log = read_log(cut)
    assert not log.finished and len(log.problems) == 1 and "cut short" in log.problems[0]
    counts = {k: len(s) for k, s in log.series.items()}
    assert all(0.4 * N < c < 0.7 * N for c in counts.values()), counts
    result = recover(cut, tmp_path / "whole.mcap")
    assert not result.was_finished and result.messages == sum(counts.values())
    with open(tmp_path / "whole.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_summary().statistics.message_count == sum(counts.values())
        assert {m.name for m in reader.iter_metadata()} == {"vehicle", "scenario"}


def test_a_corrupt_chunk_costs_only_itself(synthetic_log, tmp_path):
    bad = tmp_path / "corrupt.mcap"
    data = bytearray(synthetic_log.read_bytes())
    offset, length = chunk_spans(synthetic_log)[2]
    middle = offset + 9 + length // 2
    data[middle : middle + 64] = bytes(64)
    bad.write_bytes(bytes(data))
    log = read_log(bad)
    assert log.finished
    assert len(log.problems) == 1 and "corrupt" in log.problems[0]
    total = sum(len(s) for s in log.series.values())
    assert 0.8 * TOPICS * N < total < TOPICS * N
    result = recover(bad, tmp_path / "fixed.mcap")
    assert result.skipped_chunks == 1 and result.messages == total
    with open(tmp_path / "fixed.mcap", "rb") as f:
        assert make_reader(f).get_summary().statistics.message_count == total


def test_recovering_a_finished_file_keeps_everything(synthetic_log, tmp_path):
    result = recover(synthetic_log, tmp_path / "copy.mcap")
    assert result.was_finished and result.messages == TOPICS * N and result.channels == TOPICS
    assert summarize(tmp_path / "copy.mcap").messages == TOPICS * N
    with pytest.raises(LogError, match="another file"):
        recover(synthetic_log, synthetic_log)


def test_values_of_the_wrong_type_on_a_known_topic_are_missing_not_a_crash(tmp_path):
    """Another writer's (or a hand-edited) file: a known topic whose numbers came as strings."""
    log = read_log(write_odd_types(tmp_path / "odd_types.mcap"))
    assert np.isnan(log.topic("control/setpoint").col("x")).all()
    assert log.topic("control/setpoint").col("y").tolist() == [0.0] * 50
    odd_x = [p for p in log.problems if re.search(r"(?<!\d)50 values of x\b", p)]
    assert odd_x and "number" in odd_x[0], log.problems
    assert any("values of mode" in p for p in log.problems), log.problems


def test_bad_payloads_are_skipped_and_reported(tmp_path):
    path = tmp_path / "bad_payloads.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        cid = TopicChannels(w).channel_id(SimTruth.key(1))
        for k in range(10):
            data = (
                b"{broken"
                if k in (3, 7)
                else SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0).to_json().encode()
            )
            w.add_message(cid, k, data, k)
        w.finish()
    log = read_log(path)
    truth = log.topic("sim/truth")
    assert list(truth.t) == [0, 1, 2, 4, 5, 6, 8, 9]
    assert log.problems == ["2 messages on auv/1/sim/truth are not JSON objects; skipped"]


def test_topics_left_out_are_counted_not_decoded(tmp_path):
    """``read_log(topics=...)`` decodes only those topics: the others keep their count and
    times, and their payloads are not even parsed (a broken one is no problem)."""
    path = tmp_path / "two_topics.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        channels = TopicChannels(w)
        truth, setpoint = (
            channels.channel_id(k) for k in (SimTruth.key(1), ControlSetpoint.key(1))
        )
        for k in range(20):
            w.add_message(truth, k, SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0).to_json().encode(), k)
            w.add_message(setpoint, k, b"{broken" if k == 5 else b'{"t": 1, "x": 2}', k)
        w.finish()
    log = read_log(path, topics={"sim/truth"})
    assert list(log.topic("sim/truth").columns["x"]) == list(range(20))
    left_out = log.series["auv/1/control/setpoint"]
    assert len(left_out) == 20 and "x" not in left_out.columns
    assert log.problems == []
    assert read_log(path).problems == [
        "1 messages on auv/1/control/setpoint are not JSON objects; skipped"
    ]


def write_topic(path, key: str, payloads: list[bytes], encoding: str = "json"):
    """One channel of ``payloads`` (the recorder's schema and encoding unless another)."""
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        if encoding == "json":
            cid = TopicChannels(w).channel_id(key)
        else:
            cid = w.register_channel(key, encoding, 0)
        for k, data in enumerate(payloads):
            w.add_message(cid, k, data, k)
        w.finish()
    return path


def truth_payloads(odd: dict[int, dict]) -> list[bytes]:
    """Ten sim/truth samples, those in ``odd`` with some fields changed."""
    rows = [dataclasses.asdict(SimTruth(k, k, 0, 0, 0, 0, 0, 0, 0)) for k in range(10)]
    return [json.dumps(row | odd.get(k, {})).encode() for k, row in enumerate(rows)]


@pytest.mark.parametrize(
    ("key", "payloads", "expected"),
    [
        (
            SimTruth.key(1),
            truth_payloads({3: {"x": "3"}, 5: {"x": [5], "y": {"v": 1}}, 7: {"x": "7"}}),
            "auv/1/sim/truth: values not of the schema's type, read as missing: "
            "3 values of x (expected number), 1 values of y (expected number)",
        ),
        (
            VehicleStatus.key(1),
            [
                json.dumps({"t": k, "mode": "AUTO" if k != 4 else 4, "armed": True}).encode()
                for k in range(10)
            ],
            "auv/1/status: values not of the schema's type, read as missing: "
            "1 values of mode (expected string)",
        ),
        (
            "auv/1/extra/unknown",
            [json.dumps({"t": k, "depth": "deep" if k % 2 else k}).encode() for k in range(10)],
            "auv/1/extra/unknown: values not of its first sample's type, read as missing: "
            "5 values of depth (expected number)",
        ),
    ],
)
def test_a_sample_of_the_wrong_types_is_one_warning_per_channel_with_a_count(
    tmp_path, key, payloads, expected
):
    """Whichever sample it is (the first fixes a column's type) and whatever the topic."""
    log = read_log(write_topic(tmp_path / "odd.mcap", key, payloads))
    assert log.problems == [expected]
    assert len(log.series[key]) == 10


def test_a_channel_in_another_encoding_is_one_warning_with_a_count(tmp_path):
    path = write_topic(tmp_path / "cbor.mcap", SimTruth.key(1), truth_payloads({}), "cbor")
    log = read_log(path)
    assert log.problems == [
        "10 messages on auv/1/sim/truth are in the encoding 'cbor', not json; skipped"
    ]
    assert log.topic("sim/truth") is None


def test_parallel_decoding_gives_the_same_columns(synthetic_log, monkeypatch):
    serial = read_log(synthetic_log)
    monkeypatch.setattr(reader_module, "PARALLEL_MIN_BYTES", 0)
    parallel = read_log(synthetic_log)
    assert serial.series.keys() == parallel.series.keys()
    for key, a in serial.series.items():
        b = parallel.series[key]
        np.testing.assert_array_equal(a.t, b.t)
        assert a.columns.keys() == b.columns.keys()
        for name, col in a.columns.items():
            if col.dtype == object:
                assert list(col) == list(b.columns[name])
            else:
                np.testing.assert_array_equal(col, b.columns[name])


def test_compare_lines_the_runs_up_at_arming(synthetic_log):
    a = read_log(synthetic_log)
    b = read_log(synthetic_log)
    status_a, status = a.topic("status"), b.topic("status")
    armed_a = status_a.t[np.flatnonzero(status_a.col("armed") > 0.5)[0]]
    status.columns["armed"] = np.where(status.t < armed_a + 5.0, 0.0, 1.0)  # 5 s after A
    aligned, shift = align_at_arming(a, b)
    assert shift == pytest.approx(-5.0, abs=0.02)
    for key, s in aligned.series.items():
        assert s.t == pytest.approx(b.series[key].t + shift)
    assert align_at_arming(a, a) == (a, 0.0)


def test_status_exports_integers_booleans_and_failed_thrusters_as_written(tmp_path):
    path = tmp_path / "failure.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        cid = TopicChannels(w).channel_id(VehicleStatus.key(1))
        for k in range(20):
            failed = ("T4",) if k >= 10 else ()
            record = VehicleStatus(0.1 * k, "AUTO", 3, True, 2, "none", 10.0, 10.2, 0, failed)
            w.add_message(cid, k, record.to_json().encode(), k)
        w.finish()
    log = read_log(path)
    assert not log.problems
    events = [e.text for e in summarize(path).events]
    assert "thrusters found failed: T4" in events
    (csv_path,) = export_log(log, tmp_path / "csv").values()
    rows = list(csv.DictReader(csv_path.read_text().splitlines()))
    assert (rows[0]["mode_number"], rows[0]["armed"], rows[0]["mission_seq"]) == ("3", "true", "2")
    assert rows[0]["failed_thrusters"] == "" and rows[-1]["failed_thrusters"] == "T4"


def test_topics_without_t_do_not_stretch_the_duration(tmp_path):
    """An unknown topic without t is stamped with its receive time by the recorder."""
    path = tmp_path / "no_t.mcap"
    wall = 1_900_000_000_000_000_000
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        channels = TopicChannels(w)
        for k in range(101):
            truth = SimTruth(k / 10, 0, 0, 0, 0, 0, 0, 0, 0).to_json().encode()
            log_time = wall + k * 10_000_000
            w.add_message(channels.channel_id(SimTruth.key(1)), log_time, truth, k * 100_000_000)
            note = b'{"note": "%d"}' % k
            w.add_message(
                channels.channel_id("auv/1/notes"), log_time, note, publish_time_ns(note, log_time)
            )
        w.finish()
    s = summarize(path)
    assert s.duration_s == pytest.approx(10.0)
    notes = next(ts for ts in s.topics if ts.key == "auv/1/notes")
    assert not notes.sim_time and notes.count == 101 and notes.rate_hz == pytest.approx(100.0)
    assert next(ts for ts in s.topics if ts.key == "auv/1/sim/truth").sim_time
