"""Read an MCAP recording into per-topic numeric columns, robustly and fast.

The file is walked record by record from the start, so finished files, killed recordings (no
summary; the last chunk cut short) and damaged ones read the same way: every complete record
is used, and what could not be read is reported as one-line ``problems``.

Speed (a 1-hour 100 Hz log is two million messages): the walk only notes where chunks are;
chunks are then decoded a topic at a time with one JSON parse per topic and chunk (columns.py),
on every core for big files (JSON parsing is the cost, and it holds the GIL). The walk is
hand-written: mcap's NonSeekingReader takes 2.6x as long for the same columns
(tools/bench_log_reader.py).
"""

from __future__ import annotations

import io
import multiprocessing
import os
import struct
import zlib
from collections import Counter
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, TypeVar

import lz4.frame
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata

from auvlink.topics import parse_key
from groundstation.logreview.columns import Columns, Part, Series, conform, merge

MAGIC = b"\x89MCAP0\r\n"
OP_FOOTER, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_METADATA = 0x02, 0x04, 0x05, 0x06, 0x0C
_MESSAGE_HEAD = struct.Struct("<HIQQ")
_MESSAGE_RECORD = struct.Struct("<BQHIQQ")
_RECORD_HEAD = struct.Struct("<BQ")
_CHUNK_HEAD = struct.Struct("<QQQII")
PARALLEL_MIN_BYTES = 16 << 20
RECOVER_HINT = "`groundstation log recover` rebuilds it"

T = TypeVar("T")
Span = tuple[int, int]  # (offset of the chunk record, length of its body)


class LogError(Exception):
    """The file cannot be read at all (missing, empty, not MCAP): one clear line."""


@dataclass
class LogData:
    """What a file holds: series by key, metadata records, and what could not be read."""

    path: Path
    series: dict[str, Series]
    metadata: dict[str, dict[str, str]]
    problems: list[str] = field(default_factory=list)
    finished: bool = False

    @property
    def message_count(self) -> int:
        """Messages read."""
        return sum(len(s) for s in self.series.values())

    def sysids(self) -> list[int]:
        """Vehicle system ids that appear in the keys."""
        return sorted({p[0] for k in self.series if (p := parse_key(k))})

    def only(self, sysid: int) -> LogData:
        """The part of a fleet's log that is one vehicle's: its topics, its metadata records
        (under their plain names) and the records of no vehicle (the recording's)."""
        series = {k: s for k, s in self.series.items() if (p := parse_key(k)) and p[0] == sysid}
        metadata = {}
        for name, record in self.metadata.items():
            owner = record.get("sysid")
            if owner is None or owner == str(sysid):
                metadata.setdefault(name.split("@", 1)[0], record)
        return LogData(self.path, series, metadata, list(self.problems), self.finished)

    def topic(self, topic: str, sysid: int | None = None) -> Series | None:
        """The series of ``topic`` (e.g. ``sim/truth``) of ``sysid`` (default: the first)."""
        ids = [sysid] if sysid is not None else self.sysids()[:1]
        for key, s in self.series.items():
            parsed = parse_key(key)
            if parsed and parsed[1] == topic and parsed[0] in ids:
                return s
        return None


# --- chunk decoding (runs in worker processes for big files) ----------------------------


@dataclass
class _Decoded:
    """What a run of chunks held: parts by channel id, the channels declared, damage."""

    parts: dict[int, Part]
    channels: dict[int, Channel]
    problems: list[str]


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        return zstandard.decompress(data, size)
    if compression == "lz4":
        return lz4.frame.decompress(data)
    raise ValueError(f"unsupported compression {compression!r}")


def _chunk_records(body: bytes) -> bytes:
    """The uncompressed records of a chunk record's body (ValueError if damaged)."""
    try:
        _, _, size, crc, clen = _CHUNK_HEAD.unpack_from(body, 0)
        compression = body[32 : 32 + clen].decode()
        (rlen,) = struct.unpack_from("<Q", body, 32 + clen)
        start = 40 + clen
        data = _decompress(compression, body[start : start + rlen], size)
    except (struct.error, UnicodeDecodeError, zstandard.ZstdError, RuntimeError) as exc:
        raise ValueError(str(exc)) from None
    if crc and zlib.crc32(data) != crc:
        raise ValueError("CRC mismatch")
    return data


class _Batches:
    """Messages grouped by channel between two channel declarations."""

    def __init__(self, skip: frozenset[int]) -> None:
        self.skip = skip
        self.columns: dict[int, Columns] = {}
        self.pending: dict[int, tuple[list, list, list]] = {}

    def message(self, channel_id: int, log_time: int, publish_time: int, data: bytes) -> None:
        entry = self.pending.get(channel_id)
        if entry is None:
            entry = self.pending[channel_id] = ([], [], [])
        entry[0].append(data)
        entry[1].append(log_time)
        entry[2].append(publish_time)

    def flush(self) -> None:
        """Columns of the pending messages; those of skipped channels only counted."""
        skip = self.skip
        for channel_id, (payloads, log_times, publish_times) in self.pending.items():
            cols = self.columns.get(channel_id)
            if cols is None:
                cols = self.columns[channel_id] = Columns()
            if channel_id in skip:
                cols.add_times(log_times, publish_times)
            else:
                cols.add(payloads, log_times, publish_times)
        self.pending = {}

    def parts(self) -> dict[int, Part]:
        self.flush()
        return {cid: c.part() for cid, c in self.columns.items() if c.count or c.bad}


def _decode_spans(path: str, spans: list[Span], skip: frozenset[int]) -> _Decoded:
    """Decode the chunks at ``spans``; messages of channels in ``skip`` are only counted."""
    batches = _Batches(skip)
    channels: dict[int, Channel] = {}
    problems: list[str] = []
    with open(path, "rb") as f:
        for offset, length in spans:
            f.seek(offset + 9)
            try:
                data = _chunk_records(f.read(length))
            except ValueError as exc:
                problems.append(f"chunk at byte {offset} is corrupt ({exc}); skipped")
                continue
            for channel in _walk_chunk(data, batches, offset, problems):
                channels[channel.id] = channel
            batches.flush()
    return _Decoded(batches.parts(), channels, problems)


def _walk_chunk(
    data: bytes, batches: _Batches, offset: int, problems: list[str]
) -> Iterator[Channel]:
    """Queue a chunk's messages on ``batches``; yields its channel records. The hot loop."""
    unpack_message, unpack_head = _MESSAGE_RECORD.unpack_from, _RECORD_HEAD.unpack_from
    pending = batches.pending
    pos, n = 0, len(data)
    while pos + 9 <= n:
        if pos + 31 <= n:
            op, rlen, cid, _, log_time, publish_time = unpack_message(data, pos)
        else:
            op, rlen = unpack_head(data, pos)
        end = pos + 9 + rlen
        if end > n:
            problems.append(f"chunk at byte {offset} has a cut record; rest skipped")
            break
        if op == OP_MESSAGE:
            entry = pending.get(cid)
            if entry is None:
                entry = pending[cid] = ([], [], [])
            entry[0].append(data[pos + 31 : end])
            entry[1].append(log_time)
            entry[2].append(publish_time)
        elif op == OP_CHANNEL:
            batches.flush()
            pending = batches.pending
            yield read_record(Channel, data[pos + 9 : end])
        pos = end


def read_record(kind: type[T], body: bytes) -> T:
    """One record of mcap's ``kind`` (Channel, Metadata, Chunk, ...) from its whole body;
    ValueError if it is damaged."""
    stream = ReadDataStream(io.BytesIO(body))
    try:
        return kind.read(stream, len(body)) if kind is Message else kind.read(stream)
    except (McapError, struct.error, UnicodeDecodeError, ValueError) as exc:
        raise ValueError(f"bad {kind.__name__} record: {exc}") from None


# --- the walk of the top-level records ---------------------------------------------------


@dataclass
class _Scan:
    """Top-level content: chunk positions, channels and metadata outside chunks, damage."""

    spans: list[Span] = field(default_factory=list)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    loose: _Batches = field(default_factory=lambda: _Batches(frozenset()))
    problems: list[str] = field(default_factory=list)
    finished: bool = False


class RecordWalk:
    """The top-level records of an MCAP file as far as they are whole, in file order.

    Iterating gives (offset, opcode, body length) with the file positioned at the body; it
    stops after the footer, at the end of the file, or before a record the file cuts short.
    Then ``finished`` says whether the footer was reached, ``end`` is the byte where the whole
    records end, and ``problem`` says why the walk stopped early (empty for a finished file).
    Both the reader and ``recover`` walk files this way: a cut costs only the cut record.
    """

    def __init__(self, f: BinaryIO, size: int) -> None:
        self.f = f
        self.size = size
        self.end = len(MAGIC)
        self.finished = False
        self.problem = ""

    def __iter__(self) -> Iterator[tuple[int, int, int]]:
        offset = len(MAGIC)
        while True:
            self.f.seek(offset)
            head = self.f.read(9)
            if not head:
                self.problem = (
                    f"file ends at byte {offset} without a footer (a killed recording?); "
                    + RECOVER_HINT
                )
                return
            if len(head) < 9:
                break
            op, length = _RECORD_HEAD.unpack(head)
            if offset + 9 + length > self.size:
                break
            yield offset, op, length
            offset += 9 + length
            self.end = offset
            if op == OP_FOOTER:
                self.finished = True
                return
        self.problem = (
            f"file is cut short in the record at byte {offset} (a killed recording?); "
            + RECOVER_HINT
        )


def _scan(f: BinaryIO, size: int) -> _Scan:
    scan = _Scan()
    walk = RecordWalk(f, size)
    for offset, op, length in walk:
        if op == OP_CHUNK:
            scan.spans.append((offset, length))
            continue
        try:
            _top_record(scan, op, f.read(length))
        except ValueError as exc:
            scan.problems.append(f"record at byte {offset}: {exc}; skipped")
    if walk.problem:
        scan.problems.append(walk.problem)
    scan.finished = walk.finished
    return scan


def _top_record(scan: _Scan, op: int, body: bytes) -> None:
    if op == OP_MESSAGE:
        if len(body) < _MESSAGE_HEAD.size:
            raise ValueError("bad Message record: shorter than its fields")
        cid, _, log_time, publish_time = _MESSAGE_HEAD.unpack_from(body, 0)
        scan.loose.message(cid, log_time, publish_time, body[22:])
    elif op == OP_CHANNEL:
        channel = read_record(Channel, body)
        scan.channels.setdefault(channel.id, channel)
    elif op == OP_METADATA:
        m = read_record(Metadata, body)
        scan.metadata[_metadata_name(scan.metadata, m.name, dict(m.metadata))] = dict(m.metadata)


def _metadata_name(known: dict[str, dict[str, str]], name: str, record: dict[str, str]) -> str:
    """A fleet's log has one ``vehicle`` (``scenario``, ...) record per vehicle: the second and
    later are kept as ``NAME@SYSID`` (``LogData.only`` gives each vehicle its own back)."""
    if name not in known or known[name] == record:
        return name
    return f"{name}@{record.get('sysid', len(known))}"


def _split(spans: list[Span], n: int) -> list[list[Span]]:
    """Contiguous groups of about equal bytes (file order is kept within and across)."""
    total = sum(length for _, length in spans)
    groups: list[list[Span]] = [[] for _ in range(n)]
    done = 0
    for span in spans:
        groups[min(n - 1, done * n // max(total, 1))].append(span)
        done += span[1]
    return [g for g in groups if g]


def _decode_all(path: Path, spans: list[Span], skip: frozenset[int]) -> list[_Decoded]:
    workers = min(os.cpu_count() or 1, 4)
    if workers < 2 or sum(length for _, length in spans) < PARALLEL_MIN_BYTES:
        return [_decode_spans(str(path), spans, skip)]
    groups = _split(spans, workers)
    ctx = multiprocessing.get_context("spawn")
    try:
        with ProcessPoolExecutor(len(groups), mp_context=ctx) as pool:
            futures = [pool.submit(_decode_spans, str(path), g, skip) for g in groups]
            return [fut.result() for fut in futures]
    except (OSError, BrokenProcessPool):  # no processes to be had: do it here
        return [_decode_spans(str(path), spans, skip)]


def read_log(path: str | Path, topics: Iterable[str] | None = None) -> LogData:
    """Read a recording; ``topics`` (e.g. ``{"sim/truth"}``) limits what is decoded.

    Topics left out are still counted (their t is the publish time, no columns).
    Raises LogError only when nothing can be read (missing, empty, not MCAP); otherwise damage
    is listed in ``problems`` and everything readable is returned.
    """
    p = Path(path)
    try:
        with open(p, "rb") as f:
            size = os.fstat(f.fileno()).st_size
            if size == 0:
                raise LogError(f"{p}: empty file")
            if f.read(8) != MAGIC:
                raise LogError(f"{p}: not an MCAP file")
            scan = _scan(f, size)
    except OSError as exc:
        raise LogError(f"{p}: {exc.strerror}") from None
    wanted = set(topics) if topics is not None else None

    def is_wanted(channel: Channel) -> bool:
        parsed = parse_key(channel.topic)
        topic = parsed[1] if parsed else channel.topic
        return channel.message_encoding == "json" and (wanted is None or topic in wanted)

    skip = frozenset(cid for cid, ch in scan.channels.items() if not is_wanted(ch))
    decoded = _decode_all(p, scan.spans, skip)
    channels = dict(scan.channels)
    parts: dict[int, list[Part]] = {}
    problems = list(scan.problems)
    for d in [*decoded, _Decoded(scan.loose.parts(), {}, [])]:
        for cid, ch in d.channels.items():
            channels.setdefault(cid, ch)
        for cid, part in d.parts.items():
            parts.setdefault(cid, []).append(part)
        problems += d.problems
    series, orphans = {}, 0
    for cid, plist in parts.items():
        channel = channels.get(cid)
        if channel is None:
            orphans += sum(pt.log_time.size for pt in plist)
            continue
        if channel.message_encoding != "json":
            n = sum(pt.log_time.size + pt.bad for pt in plist)
            problems.append(
                f"{n} messages on {channel.topic} are in the encoding "
                f"{channel.message_encoding!r}, not json; skipped"
            )
            continue
        bad = sum(pt.bad for pt in plist)
        if bad:
            problems.append(f"{bad} messages on {channel.topic} are not JSON objects; skipped")
        if any(pt.log_time.size for pt in plist):
            series[channel.topic] = merged = merge(channel.topic, plist)
            problem = conform(merged, sum((pt.odd for pt in plist), Counter()))
            if problem:
                problems.append(problem)
    if orphans:
        problems.append(f"{orphans} messages on undeclared channels; skipped")
    return LogData(p, series, scan.metadata, problems, scan.finished)
