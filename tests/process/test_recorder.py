"""The recorder as a user runs it: its own process, stopped by SIGTERM or killed by SIGKILL."""

from __future__ import annotations

import dataclasses
import json
import signal
import subprocess
import time
from collections import Counter

import pytest
from mcap.reader import make_reader

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import RECORD_TYPES, PoseInFrame, SimTruth, record_type_for_key
from auvlink.vehicle import load_vehicle
from groundstation.recorder import PERMISSIVE_SCHEMA, Recorder, publish_time_ns
from sitl.scenario import load_scenario
from tests.bus_harness import GROUNDSTATION, free_endpoint, start_groundstation, stop, wait_for
from tests.unit.auvlink.test_topics import sample

UNKNOWN_KEY = "auv/1/experiment/notes"
MAGIC = b"\x89MCAP0\r\n"


def test_publish_time_is_the_simulation_time():
    assert publish_time_ns(SimTruth(12.5, *[0.0] * 8).to_json().encode(), 7) == 12_500_000_000
    pose = PoseInFrame.from_ned(3.25, 0, 0, 0, 0).to_json().encode()
    assert publish_time_ns(pose, 7) == 3_250_000_000
    assert publish_time_ns(b'{"t":null,"x":1}', 7) == 7
    assert publish_time_ns(b'{"other": 1}', 7) == 7
    assert publish_time_ns(b"not json", 7) == 7
    assert publish_time_ns(b'{"t": 2.0}', 7) == 2_000_000_000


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
    proc = start_groundstation(
        "record", "-o", str(out), "--zenoh-endpoint", endpoint,
        "--meta", "operator=test", "--meta-file", f"vehicle={vehicle}",
    )  # fmt: skip
    n = 1500
    try:
        with open_bus(BusConfig(connect=(endpoint,))) as bus:
            pub = BusPublisher(bus, 1, block=True)  # a burst: wait rather than drop
            assert pub.wait_matched(20.0), proc.stderr.read() if proc.poll() else ""
            extra = bus.declare_publisher(UNKNOWN_KEY, block=True)
            for i in range(n):
                for record in records_for(i):
                    pub.publish(record)
                extra.put(b'{"t":%r,"note":"n"}' % (i / 100.0))
            time.sleep(1.0)
    finally:
        rc = stop(proc, signal.SIGTERM)
    stderr = proc.stderr.read()
    assert rc == 0, stderr
    assert f"wrote {out}: {n * (len(RECORD_TYPES) + 1)} messages" in stderr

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
        assert all(abs(m.log_time / 1e9 - time.time()) < 120 for m in ms[:1])
        rt = record_type_for_key(topic)
        if rt is not None:
            rt.from_json(ms[-1].data)
    assert metadata["recording"]["operator"] == "test"
    assert json.loads(metadata["vehicle"]["m11"]) == 215.0


def test_sigkill_loses_at_most_about_a_second_and_recover_makes_it_whole(tmp_path):
    endpoint = free_endpoint()
    out = tmp_path / "killed.mcap"
    proc = start_groundstation("record", "-o", str(out), "--zenoh-endpoint", endpoint)
    rate = 400  # ticks per second, 7 topics each
    sent_at: list[float] = []
    try:
        with open_bus(BusConfig(connect=(endpoint,))) as bus:
            pub = BusPublisher(bus, 1, block=True)  # a burst: wait rather than drop
            assert pub.wait_matched(20.0)
            start = time.monotonic()
            i = 0
            while time.monotonic() - start < 3.0:
                for record in records_for(i):
                    pub.publish(record)
                sent_at.append(time.time())
                i += 1
                time.sleep(max(0.0, start + i / rate - time.monotonic()))
                if i == int(2.5 * rate):
                    killed_at = time.time()
                    proc.kill()
    finally:
        stop(proc, signal.SIGKILL)
    data = out.read_bytes()
    assert len(data) > 10_000 and not data.endswith(MAGIC)  # unfinished, but not empty

    done = subprocess.run(
        [str(GROUNDSTATION), "log", "recover", str(out)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    recovered = tmp_path / "killed.recovered.mcap"
    assert f"wrote {recovered}" in done.stdout
    summary, messages, _ = read_mcap(recovered)
    assert summary.statistics.message_count == len(messages) > 0
    sent_before_kill = sum(t < killed_at for t in sent_at)
    per_topic = Counter(topic for topic, _ in messages)
    assert len(per_topic) == len(RECORD_TYPES)
    for topic, count in per_topic.items():
        # a prefix of what was sent, missing at most about a second
        ms = [m for tp, m in messages if tp == topic]
        assert [m.sequence for m in ms] == list(range(1, count + 1))
        assert count >= sent_before_kill - 1.2 * rate, (topic, count, sent_before_kill)
    last_log_time = max(m.log_time for _, m in messages) / 1e9
    assert last_log_time > killed_at - 1.2


def test_recorder_flushes_chunks_in_time_and_closes_cleanly(tmp_path):
    """In process: the file on disk grows while recording (chunks closed every 0.5 s)."""
    endpoint = free_endpoint()
    path = tmp_path / "inproc.mcap"
    with (
        open_bus(BusConfig(endpoint=endpoint)) as bus,
        open_bus(BusConfig(endpoint=endpoint)) as client,
    ):
        recorder = Recorder(bus, path, {"scenario": {"name": "none", "seed": 3}})
        pub = BusPublisher(client, 1, [SimTruth])
        assert pub.wait_matched(10.0)
        size_at_start = path.stat().st_size
        for i in range(50):
            pub.publish(SimTruth(i * 0.01, *[0.0] * 8))
        assert wait_for(lambda: recorder.stats().written == 50, 5.0)
        assert wait_for(lambda: path.stat().st_size > size_at_start + 500, 2.0)
        stats = recorder.close()
        assert recorder.close() == stats  # twice is harmless
    assert stats.received == stats.written == 50 and stats.topics == {SimTruth.key(1): 50}
    summary, messages, metadata = read_mcap(path)
    assert len(messages) == 50 and metadata["scenario"] == {"name": "none", "seed": "3"}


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
    done = subprocess.run(
        [str(GROUNDSTATION), "record", "-o", str(out), *args],
        capture_output=True, text=True, timeout=30,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]
    assert not out.exists()


def test_an_existing_file_is_not_overwritten(tmp_path):
    out = tmp_path / "keep.mcap"
    out.write_bytes(b"precious")
    done = subprocess.run(
        [str(GROUNDSTATION), "record", "-o", str(out), "--duration", "1"],
        capture_output=True, text=True, timeout=30,
    )  # fmt: skip
    assert done.returncode == 2 and "exists (use --force" in done.stderr
    assert out.read_bytes() == b"precious"


def test_duration_stops_the_recording(tmp_path):
    out = tmp_path / "short.mcap"
    started = time.monotonic()
    done = subprocess.run(
        [str(GROUNDSTATION), "record", "-o", str(out), "--duration", "0.5",
         "--zenoh-endpoint", free_endpoint()],
        capture_output=True, text=True, timeout=30,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert time.monotonic() - started < 15
    summary, messages, metadata = read_mcap(out)
    assert messages == [] and "recording" in metadata
    assert "warning: nothing was heard on the bus" in done.stderr  # nobody there: said so


def test_a_recording_names_the_vehicle_file_scenario_and_parameters_the_processes_ran(
    stack, tmp_path
):
    path = tmp_path / "described.mcap"
    recorder = stack.recorder(path)
    stack.wait_bus()
    sim = stack.sitl("--lockstep", "--scenario", "current-0.3", "--seed", "7")
    ap = stack.autopilot("--controller", "pid")
    stack.wait_heartbeat()
    time.sleep(1.0)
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
