"""The recordings the log-review tests read: the synthetic one
(groundstation/logreview/synthetic.py), a run whose statistics are known in advance, and a
small one made by the real recorder from a real bus, chunk by chunk."""

from __future__ import annotations

import dataclasses
import io
import json
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk
from mcap.writer import Writer

from auvlink.bus import BusConfig, BusPublisher, open_bus
from auvlink.topics import RECORD_TYPES, ControlSetpoint, PoseInFrame, SimTruth, VehicleStatus
from groundstation.logreview.reader import read_log
from groundstation.logreview.synthetic import write_synthetic_log
from groundstation.recorder import Recorder, TopicChannels
from tests.support.bus import free_endpoint, wait_for
from tests.support.records import sample

DURATION, RATE = 60.0, 100.0
N = int(DURATION * RATE)
"""Messages per topic."""
TOPICS = 7
"""Topics in the log: the six of a vehicle and one the recorder does not know."""


def write_synthetic(path: Path) -> Path:
    write_synthetic_log(path, DURATION, RATE, extra_topic=True)
    return path


def cut_copy(source: Path, target: Path, fraction: float) -> Path:
    """The first ``fraction`` of ``source`` written to ``target``: a recording killed early."""
    data = source.read_bytes()
    target.write_bytes(data[: int(len(data) * fraction)])
    return target


def write_odd_types(path: Path) -> Path:
    """Another writer's (or a hand-edited) file: 50 records on three known topics, the
    setpoint's x written as a string and the status's mode and armed of the wrong types."""
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        channels = TopicChannels(w)
        truth, setpoint, status = (
            channels.channel_id(k)
            for k in (SimTruth.key(1), ControlSetpoint.key(1), VehicleStatus.key(1))
        )
        for k in range(50):
            t = 0.01 * k
            ns = round(t * 1e9)
            w.add_message(truth, ns, SimTruth(t, 0.1, 0, 0, 0, 0, 0, 0, 0).to_json().encode(), ns)
            odd = {"t": t, "x": "0.0", "y": 0.0, "z": 0.0, "psi": 0.0}
            w.add_message(setpoint, ns, json.dumps(odd).encode(), ns)
            w.add_message(status, ns, json.dumps({"t": t, "mode": 3, "armed": "yes"}).encode(), ns)
        w.finish()
    return path


def messages_on_disk(path) -> int:
    """Messages of a recording in progress that are on disk already (closed chunks), read as
    a killed file is read: as far as it goes."""
    try:
        return sum(len(s) for s in read_log(path, topics=()).series.values())
    except Exception:  # nothing written yet, or a header half-way
        return 0


def wait_until_recorded(path, total: int, timeout: float = 60.0) -> None:
    """Wait until a recording in progress holds ``total`` messages on disk (the processes
    have stopped; what they published is still on its way), at most ``timeout`` s. It does
    not assert: the comparison of the finished file, topic by topic, says what is missing."""
    wait_for(lambda: messages_on_disk(path) >= total, timeout, period=0.2)


def record_bus_log(path: Path, chunks: int = 6, ticks: int = 5) -> Path:
    """A small real recording: ``groundstation record``'s Recorder on a real Zenoh bus, every
    topic of a vehicle published ``ticks`` times for each of ``chunks`` chunks (each burst
    waited for on disk before the next, so that each closes a chunk of its own)."""
    endpoint = free_endpoint()
    with (
        open_bus(BusConfig(endpoint=endpoint)) as bus,
        open_bus(BusConfig(endpoint=endpoint)) as client,
    ):
        recorder = Recorder(bus, path, {"scenario": {"name": "none", "seed": 1}}, flush_period=0.05)
        publisher = BusPublisher(client, 1, RECORD_TYPES)
        assert publisher.wait_matched(10.0)
        published = 0
        for burst in range(chunks):
            size = path.stat().st_size
            for tick in range(ticks):
                t = 0.01 * (burst * ticks + tick)
                for record_type in RECORD_TYPES:
                    if record_type is PoseInFrame:
                        publisher.publish(PoseInFrame.from_ned(t, t, 0.0, 1.0, 0.1))
                    else:
                        publisher.publish(dataclasses.replace(sample(record_type), t=t))
                    published += 1
            assert wait_for(lambda n=published: recorder.stats().written == n, 30.0)
            assert wait_for(lambda s=size: path.stat().st_size > s, 30.0)
        recorder.close()
    return path


def chunk_messages(path: Path) -> list[tuple[int, list[Message]]]:
    """Each chunk of a finished file: the byte where its record ends, and its messages."""
    with open(path, "rb") as f:
        indexes = make_reader(f).get_summary().chunk_indexes
        chunks = []
        for index in sorted(indexes, key=lambda i: i.chunk_start_offset):
            f.seek(index.chunk_start_offset + 9)
            body = f.read(index.chunk_length - 9)
            chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
            messages = [r for r in breakup_chunk(chunk) if isinstance(r, Message)]
            chunks.append((index.chunk_start_offset + index.chunk_length, messages))
    return chunks
