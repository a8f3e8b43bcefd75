"""MCAP recorder of the bus: every ``auv/**`` message, JSON with its JSON Schema.

Samples wait in a bounded queue on Zenoh's side (no Python callback per sample: at ~60k msg/s,
a lockstep run at 100x, handing each one to Python from Zenoh's threads cost more than writing
it); one writer thread drains the queue and does all the work. When the queue is full Zenoh
holds back the sender instead of dropping. mcap's
Writer keeps the open chunk in memory, so the writer closes the chunk at least every
``flush_period`` seconds: a SIGKILL loses at most about that much. ``close`` (on SIGINT or
SIGTERM) finishes the file with its summary and indexes.

Channels: topic = bus key, message encoding ``json``, schema encoding ``jsonschema`` with the
schema from ``auvlink.topics`` where the key is known, a permissive one otherwise. Log time is
the receive time (Unix ns), publish time the record's simulation time t (ns).

Metadata: what the caller passes, plus what the processes of each vehicle say about themselves
(``auvlink.describe``: vehicle file, scenario, simulator options, autopilot and parameters),
asked for as soon as the vehicle's first message arrives.
"""

from __future__ import annotations

import json
import math
import threading
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import zenoh
from mcap.writer import CompressionType, Writer

from auvlink.bus import Bus
from auvlink.describe import config_key, decode, strings
from auvlink.topics import parse_key, record_type_for_key
from groundstation.mcap_writer import ChunkWriter

KEY_EXPR = "auv/**"
FLUSH_PERIOD_S = 0.5
BURST = 5_000
"""Most samples taken from the queue between two looks at the clock (flush, descriptions)."""
QUEUE_CAPACITY = 200_000
"""Samples Zenoh holds for the writer: over 3 s of a lockstep run at 100x."""
PERMISSIVE_SCHEMA = json.dumps(
    {"description": "a topic this recorder version does not know; any JSON value"}
).encode()
_SEQUENCE_MASK = 0xFFFF_FFFF
_T_PREFIX = b'{"t":'
_NEVER = 1e10
"""Seconds: a simulation time beyond this (three centuries) is not a time."""


@dataclass(frozen=True)
class RecorderStats:
    """What the recorder has taken from the bus and written so far. Samples still waiting in
    Zenoh's queue are not counted: that queue cannot be looked into."""

    received: int
    written: int
    topics: dict[str, int]
    bytes_written: int


def publish_time_ns(payload: bytes, default: int) -> int:
    """Simulation time of a record in ns: ``t`` (or foxglove ``timestamp``); else ``default``.

    Records from ``auvlink.topics`` start with ``{"t":``, which is read without a JSON parse.
    """
    t: Any = None
    if payload.startswith(_T_PREFIX):
        end = payload.find(b",", 5)
        try:
            t = float(payload[5:end] if end > 0 else payload[5:-1])
        except ValueError:
            return default
        return round(t * 1e9) if 0.0 <= t < _NEVER else default  # NaN fails both: hot path
    else:
        try:
            obj = json.loads(payload)
        except (ValueError, UnicodeDecodeError):
            obj = None
        if isinstance(obj, dict):
            t = obj.get("t")
            stamp = obj.get("timestamp")
            if t is None and isinstance(stamp, dict):
                sec, nsec = stamp.get("sec"), stamp.get("nsec")
                if isinstance(sec, int) and isinstance(nsec, int):
                    return max(0, sec * 1_000_000_000 + nsec)
    if isinstance(t, int | float) and not isinstance(t, bool) and math.isfinite(t) and t >= 0:
        return int(round(t * 1e9))
    return default


class _CountingFile:
    """A binary file that counts bytes written (for the status line)."""

    def __init__(self, f: BinaryIO) -> None:
        self._f = f
        self.count = 0

    def write(self, data: bytes) -> int:
        self.count += len(data)
        return self._f.write(data)

    def tell(self) -> int:
        return self._f.tell()

    def flush(self) -> None:
        self._f.flush()

    def close(self) -> None:
        self._f.close()


class TopicChannels:
    """MCAP channels of bus keys: a known topic gets its schema, any other a permissive one."""

    def __init__(self, writer: Writer) -> None:
        self._writer = writer
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}

    def channel_id(self, key: str) -> int:
        """The channel of ``key``, registered (with its schema) on first use."""
        channel_id = self._channels.get(key)
        if channel_id is not None:
            return channel_id
        record_type = record_type_for_key(key)
        if record_type is not None:
            name, data = record_type.SCHEMA_NAME, record_type.schema_bytes()
        else:
            name, data = key, PERMISSIVE_SCHEMA
        schema_id = self._schemas.get(name)
        if schema_id is None:
            schema_id = self._schemas[name] = self._writer.register_schema(name, "jsonschema", data)
        channel_id = self._channels[key] = self._writer.register_channel(key, "json", schema_id)
        return channel_id


class Recorder:
    """Record the bus to an MCAP file until ``close``.

    ``metadata`` maps a record name (e.g. "vehicle", "parameters", "scenario") to key-value
    data; each becomes one MCAP Metadata record.
    """

    def __init__(
        self,
        bus: Bus,
        path: str | Path,
        metadata: Mapping[str, Mapping[str, Any]] | None = None,
        key_expr: str = KEY_EXPR,
        flush_period: float = FLUSH_PERIOD_S,
    ) -> None:
        self.path = Path(path)
        self._flush_period = flush_period
        self._queue: deque[tuple[str | None, Any, int]] = deque()
        self._written = 0
        self._received = 0
        self._closed = False
        self._channel_counts: dict[str, list[int]] = {}
        """Bus key -> [MCAP channel id, messages written]."""
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._bus = bus
        self._described: set[tuple[int, str]] = set()
        self._asking: list[threading.Thread] = []
        self.descriptions = 0
        """Metadata records written from the processes' own descriptions."""
        self._file = _CountingFile(open(self.path, "wb"))  # noqa: SIM115 - closed in close()
        self._writer = ChunkWriter(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="auv-ladrc-sitl groundstation")
        self._channels = TopicChannels(self._writer)
        for name, data in (metadata or {}).items():
            self._writer.add_metadata(str(name), strings(data))
        self._writer.flush()
        self._subscriber: zenoh.Subscriber | None = bus.subscribe_queue(key_expr, QUEUE_CAPACITY)
        self._samples = self._subscriber.handler
        """Still readable once the subscriber is undeclared: close drains it."""
        self._thread = threading.Thread(target=self._run, name="mcap-writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._write_loop()
        except BaseException as exc:  # reported by .error and close()
            self._error = exc

    def _write_loop(self) -> None:
        queue, writer = self._queue, self._writer
        last_flush = time.monotonic()
        dirty = False
        while True:
            stopping = self._stop.is_set()
            while queue:  # descriptions from _ask_description
                for name, record in queue.popleft()[1].items():
                    writer.add_metadata(name, record)
                    self.descriptions += 1
            burst = self._take_burst()
            if burst:
                writer.add_messages(burst)
                self._written += len(burst)
                dirty = True
            now = time.monotonic()
            if dirty and now - last_flush >= self._flush_period:
                writer.flush()
                dirty, last_flush = False, now
            if not burst:
                if stopping:
                    return
                time.sleep(0.002)

    def _take_burst(self) -> list[tuple[int, int, bytes, int, int]]:
        """The samples waiting in Zenoh's queue (at most BURST), as MCAP messages: the hot
        loop of a recording, ~1.5 us per sample."""
        burst: list[tuple[int, int, bytes, int, int]] = []
        append, receive = burst.append, self._samples.try_recv
        channels, new_channel, now = self._channel_counts, self._new_channel, time.time_ns
        try:
            for _ in range(BURST):
                sample = receive()
                if sample is None:
                    break
                key, payload, log_time = str(sample.key_expr), sample.payload.to_bytes(), now()
                channel = channels.get(key) or new_channel(key)
                channel[1] += 1
                sequence = channel[1] & _SEQUENCE_MASK  # MCAP's sequence has 32 bits
                append(
                    (channel[0], log_time, payload, publish_time_ns(payload, log_time), sequence)
                )
        except zenoh.ZError:  # closed by undeclaring the subscriber, and drained
            pass
        self._received += len(burst)
        return burst

    def _new_channel(self, key: str) -> list[int]:
        """[channel id, messages so far] of a key seen for the first time."""
        self._describe_vehicle_of(key)
        channel = self._channel_counts[key] = [self._channels.channel_id(key), 0]
        return channel

    def _describe_vehicle_of(self, key: str) -> None:
        """Ask the process that published ``key`` (its vehicle's simulator for ``sim/...``,
        its autopilot otherwise) to describe itself, once per process: the first message
        of each says it is up."""
        parsed = parse_key(key)
        if parsed is None:
            return
        sysid, topic = parsed
        component = "sim" if topic.startswith("sim/") else "autopilot"
        if (sysid, component) in self._described:
            return
        self._described.add((sysid, component))
        asking = threading.Thread(
            target=self._ask_description, args=(config_key(sysid, component),), daemon=True
        )
        self._asking.append(asking)
        asking.start()

    def _ask_description(self, key: str) -> None:
        try:
            replies = self._bus.query(key)
        except Exception:  # the bus closing under us: nothing to record
            return
        for _, payload in replies:
            try:
                self._queue.append((None, decode(payload), 0))
            except ValueError:
                continue

    @property
    def error(self) -> BaseException | None:
        """The writer thread's failure (e.g. disk full), if any: the recording has stopped."""
        return self._error

    def stats(self) -> RecorderStats:
        """A snapshot of the counts (approximate while recording)."""
        topics = {key: count for key, (_, count) in list(self._channel_counts.items())}
        return RecorderStats(self._received, self._written, topics, self._file.count)

    def close(self) -> RecorderStats:
        """Stop receiving, write what is queued, finish the file (summary, indexes).

        A writer failure does not raise here: it is left in ``error`` for the caller.
        """
        if self._closed:
            return self.stats()
        self._closed = True
        for asking in self._asking:
            asking.join(timeout=3.0)
        if self._subscriber is not None:
            self._subscriber.undeclare()
            self._subscriber = None
        self._stop.set()
        self._thread.join()
        try:
            if self._error is None:
                self._writer.finish()
        except OSError as exc:
            self._error = exc
        finally:
            self._file.close()
        return self.stats()
