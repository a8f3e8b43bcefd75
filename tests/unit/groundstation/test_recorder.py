"""The recorder in process, on real Zenoh sessions: publish time from the record's simulation
time, chunks on disk while recording, a clean close (the recorder as its own process:
tests/process/test_recorder.py)."""

from __future__ import annotations

from mcap.reader import make_reader

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import PoseInFrame, SimTruth
from groundstation.recorder import Recorder, publish_time_ns
from tests.support.bus import free_endpoint, wait_for


def test_publish_time_is_the_simulation_time():
    assert publish_time_ns(SimTruth(12.5, *[0.0] * 8).to_json().encode(), 7) == 12_500_000_000
    pose = PoseInFrame.from_ned(3.25, 0, 0, 0, 0).to_json().encode()
    assert publish_time_ns(pose, 7) == 3_250_000_000
    assert publish_time_ns(b'{"t":null,"x":1}', 7) == 7
    assert publish_time_ns(b'{"other": 1}', 7) == 7
    assert publish_time_ns(b"not json", 7) == 7
    assert publish_time_ns(b'{"t": 2.0}', 7) == 2_000_000_000


def test_recorder_flushes_chunks_while_recording_and_closes_cleanly(tmp_path):
    """The file on disk grows before close (chunks are closed every flush period, so a kill
    loses only the open one): waited for, not timed."""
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
        assert wait_for(lambda: recorder.stats().written == 50, 30.0)
        assert wait_for(lambda: path.stat().st_size > size_at_start + 500, 30.0)
        stats = recorder.close()
        assert recorder.close() == stats  # twice is harmless
    assert stats.received == stats.written == 50 and stats.topics == {SimTruth.key(1): 50}
    with open(path, "rb") as f:
        reader = make_reader(f)
        assert len(list(reader.iter_messages())) == 50
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert metadata["scenario"] == {"name": "none", "seed": "3"}
