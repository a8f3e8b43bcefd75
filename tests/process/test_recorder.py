"""The recorder as a user runs it: its own process, stopped by SIGTERM or killed by SIGKILL
(in process, on the same bus: tests/unit/groundstation/test_recorder.py)."""

from __future__ import annotations

import dataclasses
import json
import signal
import time
from collections import Counter

import pytest
from mcap.reader import make_reader

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import RECORD_TYPES, PoseInFrame, record_type_for_key
from auvlink.vehicle import load_vehicle
from groundstation.recorder import PERMISSIVE_SCHEMA
from sitl.scenario import load_scenario
from tests.support.bus import free_endpoint, wait_for
from tests.support.gcs import fly_until, start_recorder
from tests.support.logs import messages_on_disk
from tests.support.processes import run, start, stop
from tests.support.records import sample
from tests.support.text import number

UNKNOWN_KEY = "auv/1/experiment/notes"
MAGIC = b"\x89MCAP0\r\n"


def records_for(i: int) -> list:
    """Message i of each topic, with t = i / 100 and NaNs where floats allow them."""
    t = i / 100.0
    return [
        PoseInFrame.from_ned(t, 1.0, 2.0, 3.0, 0.5)
        if rt is PoseInFrame
        else dataclasses.replace(sample(rt), t=t)
        for rt in RECORD_TYPES
    ]


def read_mcap(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = [(ch.topic, m) for _, ch, m in reader.iter_messages()]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    return summary, messages, metadata


def test_sigterm_finishes_a_file_with_every_message(tmp_path):
    endpoint = free_endpoint()
    out = tmp_path / "run.mcap"
    vehicle = tmp_path / "vehicle.toml"
    vehicle.write_text('name = "auv"\nm11 = 215.0\n')
    proc = start(
        "groundstation", "record", "-o", out, "--zenoh-endpoint", endpoint,
        "--meta", "operator=test", "--meta-file", f"vehicle={vehicle}",
    )  # fmt: skip
    n = 1500
    total = n * (len(RECORD_TYPES) + 1)
    started_ns = time.time_ns()
    try:
        with open_bus(BusConfig(connect=(endpoint,))) as bus:
            pub = BusPublisher(bus, 1, block=True)  # a burst: wait rather than drop
            assert pub.wait_matched(20.0), proc.stderr.read() if proc.poll() else ""
            extra = bus.declare_publisher(UNKNOWN_KEY, block=True)
            for i in range(n):
                for record in records_for(i):
                    pub.publish(record)
                extra.put(b'{"t":%r,"note":"n"}' % (i / 100.0))
            assert wait_for(lambda: messages_on_disk(out) == total, 60.0, period=0.2)
    finally:
        rc = stop(proc, signal.SIGTERM)
    stopped_ns = time.time_ns()
    stderr = proc.stderr.read()
    assert rc == 0, stderr
    assert number(stderr, f"wrote {out}:") == total

    summary, messages, metadata = read_mcap(out)
    counts = Counter(topic for topic, _ in messages)
    expected = {r.key(1): n for r in RECORD_TYPES} | {UNKNOWN_KEY: n}
    assert counts == expected
    assert summary.statistics.message_count == n * len(expected)
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
        rt = record_type_for_key(channel.topic)
        if rt is None:
            assert schema.data == PERMISSIVE_SCHEMA
        else:
            assert (schema.name, schema.data) == (rt.SCHEMA_NAME, rt.schema_bytes())
    by_topic: dict[str, list] = {}
    for topic, m in messages:
        by_topic.setdefault(topic, []).append(m)
    for topic, ms in by_topic.items():
        assert [m.sequence for m in ms] == list(range(1, n + 1))
        assert [m.publish_time for m in ms] == [round(i / 100 * 1e9) for i in range(n)]
        assert all(started_ns <= m.log_time <= stopped_ns for m in ms)  # receive time, Unix
        rt = record_type_for_key(topic)
        if rt is not None:
            rt.from_json(ms[-1].data)
    assert metadata["recording"]["operator"] == "test"
    assert json.loads(metadata["vehicle"]["m11"]) == 215.0


def test_sigkill_loses_only_the_open_chunk_and_recover_makes_the_file_whole(tmp_path):
    """What the recorder had flushed before a SIGKILL (waited for on disk, not timed) is all
    in the recovered file, as a prefix of what was sent; nothing sent after the kill is."""
    endpoint = free_endpoint()
    out = tmp_path / "killed.mcap"
    proc = start("groundstation", "record", "-o", out, "--zenoh-endpoint", endpoint)
    flushed, killed_at, sent = 1000, 1500, 2000  # ticks of 7 topics each
    try:
        with open_bus(BusConfig(connect=(endpoint,))) as bus:
            pub = BusPublisher(bus, 1, block=True)  # a burst: wait rather than drop
            assert pub.wait_matched(20.0)
            for i in range(flushed):
                for record in records_for(i):
                    pub.publish(record)
            on_disk = flushed * len(RECORD_TYPES)
            assert wait_for(lambda: messages_on_disk(out) == on_disk, 60.0, period=0.2)
            for i in range(flushed, sent):
                if i == killed_at:
                    proc.kill()
                for record in records_for(i):
                    pub.publish(record)
    finally:
        stop(proc, signal.SIGKILL)
    data = out.read_bytes()
    assert not data.endswith(MAGIC)  # unfinished

    done = run("groundstation", "log", "recover", out, timeout=120)
    assert done.returncode == 0, done.stderr
    recovered = tmp_path / "killed.recovered.mcap"
    assert f"wrote {recovered}" in done.stdout
    summary, messages, _ = read_mcap(recovered)
    assert summary.statistics.message_count == len(messages)
    per_topic = Counter(topic for topic, _ in messages)
    assert set(per_topic) == {r.key(1) for r in RECORD_TYPES}
    for topic, count in per_topic.items():
        ms = [m for tp, m in messages if tp == topic]
        assert [m.sequence for m in ms] == list(range(1, count + 1))  # a prefix, no holes
        assert flushed <= count <= killed_at, (topic, count)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--duration", "-1"], "--duration must be a positive"),
        (["--meta", "novalue"], "--meta must be NAME=VALUE"),
        (["--meta-file", "x=/nonexistent.toml"], "metadata file /nonexistent.toml: cannot read"),
        (["--zenoh-endpoint", "nonsense"], "not a Zenoh endpoint"),
    ],
)
def test_bad_options_give_one_line_and_leave_no_file(tmp_path, args, needle):
    out = tmp_path / "never.mcap"
    done = run("groundstation", "record", "-o", out, *args, timeout=60)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]
    assert not out.exists()


def test_an_existing_file_is_not_overwritten(tmp_path):
    out = tmp_path / "keep.mcap"
    out.write_bytes(b"precious")
    done = run("groundstation", "record", "-o", out, "--duration", 1, timeout=60)
    assert done.returncode == 2 and "exists (use --force" in done.stderr
    assert out.read_bytes() == b"precious"


def test_duration_stops_the_recording(tmp_path):
    """It ends by itself (no signal is sent; run's timeout is only a hang guard) and
    finishes its file."""
    out = tmp_path / "short.mcap"
    done = run(
        "groundstation", "record", "-o", out, "--duration", 0.5,
        "--zenoh-endpoint", free_endpoint(), timeout=60,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary, messages, metadata = read_mcap(out)
    assert messages == [] and "recording" in metadata
    assert "warning: nothing was heard on the bus" in done.stderr  # nobody there: said so


def test_a_recording_names_the_vehicle_file_scenario_and_parameters_the_processes_ran(
    stack, tmp_path
):
    path = tmp_path / "described.mcap"
    recorder = start_recorder(stack, path)
    sim = stack.sitl("--lockstep", "--scenario", "current-0.3", "--seed", "7")
    ap = stack.autopilot("--controller", "pid")
    stack.wait_heartbeat()
    fly_until(stack, 5.0)  # the processes published, and were asked to describe themselves
    assert ap.stop() == 0 and sim.stop() == 0
    assert recorder.stop() == 0
    with open(path, "rb") as f:
        metadata = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    vehicle, scenario = metadata["vehicle"], metadata["scenario"]
    assert vehicle["name"] == "auv" and vehicle["source"] == "bundled:auv"
    assert vehicle["sysid"] == str(stack.sysid)
    assert vehicle["toml"] == load_vehicle("auv").text  # the file itself, as flown
    assert scenario["name"] == "current-0.3"
    assert scenario["toml"] == load_scenario("current-0.3").text
    assert metadata["simulator"]["lockstep"] == "true" and metadata["simulator"]["seed"] == "7"
    assert metadata["autopilot"]["controller"] == "pid"
    assert metadata["autopilot"]["vehicle_source"] == "bundled:auv"
    assert float(metadata["parameters"]["ADRC_X_WC"]) > 0
    assert "recording" in metadata  # the recorder's own record is still there
