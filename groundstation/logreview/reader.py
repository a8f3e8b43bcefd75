"""Read an MCAP recording into per-topic numeric columns, robustly and fast.

The file is walked record by record from the start, so finished files, killed recordings (no
summary; the last chunk cut short) and damaged ones read the same way: every complete record
is used, and what could not be read is reported as one-line ``problems``.

Speed (a 1-hour 100 Hz log is two million messages): the walk only notes where chunks are;
chunks are then decoded a topic at a time with one ``json.loads`` per topic and chunk, on every
core for big files (``json`` parsing is the cost, and it holds the GIL).
"""

from __future__ import annotations

import io
import json
import multiprocessing
import os
import struct
import zlib
from collections import Counter
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from functools import cache
from itertools import chain
from operator import itemgetter
from pathlib import Path
from typing import BinaryIO, TypeVar

import lz4.frame
import numpy as np
import orjson
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata

from auvlink.topics import parse_key, record_type_for_key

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
class Series:
    """One topic's messages as columns, sorted by simulation time ``t``.

    A record without ``t`` gets the MCAP publish time; where that is only the receive time
    (the recorder's stand-in), ``t`` is wall-clock Unix time and ``sim_time`` is False.

    Numbers (and booleans) are float arrays with NaN for null or missing values, arrays of
    numbers (the thruster commands) are 2-D float arrays, strings are object arrays.
    """

    key: str
    t: np.ndarray
    log_time: np.ndarray
    columns: dict[str, np.ndarray]
    sim_time: bool = True

    def __len__(self) -> int:
        return int(self.t.size)

    def col(self, name: str) -> np.ndarray:
        """A column, or all-NaN if this topic does not have it (older or other writers)."""
        c = self.columns.get(name)
        return c if c is not None else np.full(self.t.size, np.nan)

    @property
    def topic(self) -> str:
        """The key without ``auv/<sysid>/`` (e.g. ``sim/truth``), or the key itself."""
        parsed = parse_key(self.key)
        return parsed[1] if parsed else self.key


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


# --- one channel's columns ---------------------------------------------------------------


@dataclass
class _Part:
    """One channel's messages from a run of records, as arrays (what a worker returns)."""

    log_time: np.ndarray
    publish_time: np.ndarray
    columns: dict[str, np.ndarray]
    bad: int
    odd: Counter[str]
    """Field -> values read as missing in a numeric column: strings, arrays, objects."""


class _Columns:
    """Accumulates one channel's batches (payload lists) into column arrays."""

    def __init__(self) -> None:
        self.log_times: list[list[int]] = []
        self.publish_times: list[list[int]] = []
        self.numeric: dict[str, list[np.ndarray]] = {}
        self.other: dict[str, list] = {}
        self.count = 0
        self.bad = 0
        self.odd: Counter[str] = Counter()
        self._numbers: tuple[str, ...] | None = None
        self._others: tuple[str, ...] = ()

    def add_times(self, log_times: list[int], publish_times: list[int]) -> None:
        """Count messages without decoding them (t then comes from the publish time)."""
        self.count += len(log_times)
        self.log_times.append(log_times)
        self.publish_times.append(publish_times)

    def add(self, payloads: list[bytes], log_times: list[int], publish_times: list[int]) -> None:
        objects, keep = _decode(payloads)
        if len(keep) != len(payloads):
            self.bad += len(payloads) - len(keep)
            log_times = [log_times[i] for i in keep]
            publish_times = [publish_times[i] for i in keep]
        if not objects:
            return
        if self._numbers is None:
            first = objects[0]
            self._others = tuple(k for k, v in first.items() if isinstance(v, str | list | dict))
            self._numbers = tuple(k for k in first if k not in self._others)
        n_before = self.count
        self.count += len(objects)
        self.log_times.append(log_times)
        self.publish_times.append(publish_times)
        if self._numbers:
            block = _number_block(objects, self._numbers, self.odd)
            for j, name in enumerate(self._numbers):
                self.numeric.setdefault(name, []).append(block[:, j])
        for name in self._others:
            values = self.other.setdefault(name, [None] * n_before)
            values.extend(o.get(name) for o in objects)

    def part(self) -> _Part:
        columns = {k: np.concatenate(v) for k, v in self.numeric.items()}
        columns |= {k: _other_column(v) for k, v in self.other.items()}
        return _Part(_ints(self.log_times), _ints(self.publish_times), columns, self.bad, self.odd)


def _ints(batches: list[list[int]]) -> np.ndarray:
    if not batches:
        return np.zeros(0, np.int64)
    return np.concatenate([np.array(b, dtype=np.int64) for b in batches])


_NUMBER_TYPES = frozenset({int, float, bool, type(None)})


def _number_block(objects: list[dict], names: tuple[str, ...], odd: Counter[str]) -> np.ndarray:
    """(n, len(names)) floats; null, missing or non-numeric values are NaN, and the
    non-numeric ones (a string, an array, an object) are counted by field in ``odd``."""
    try:
        rows = list(map(itemgetter(*names), objects))
        values = chain.from_iterable(rows) if len(names) > 1 else rows
        if set(map(type, values)) <= _NUMBER_TYPES:  # one pass in C: the usual batch
            return np.array(rows, dtype=float).reshape(len(objects), len(names))
    except (KeyError, TypeError, ValueError):
        pass
    columns = []
    for name in names:
        values = [o.get(name) for o in objects]
        columns.append(_numbers(values))
        wrong = sum(v is not None and not isinstance(v, int | float) for v in values)
        if wrong:
            odd[name] += wrong
    return np.column_stack(columns)


def _numbers(values: Iterable) -> np.ndarray:
    return np.array(
        [float(v) if isinstance(v, int | float) else np.nan for v in values], dtype=float
    )


def _other_column(values: list) -> np.ndarray:
    """Arrays of numbers become a 2-D float array (NaN-padded), arrays of strings (the failed
    thrusters' names) one comma-separated string; anything else objects."""
    lists = [v for v in values if isinstance(v, list)]
    if lists and all(isinstance(x, str) for v in lists for x in v) and any(lists):
        values = [",".join(v) if isinstance(v, list) else v for v in values]
    elif lists:
        try:
            out = np.array(values, dtype=float)
            if out.ndim == 2:
                return out
        except (ValueError, TypeError):
            pass
        width = max((len(v) for v in values if isinstance(v, list)), default=0)
        out = np.full((len(values), width), np.nan)
        for i, v in enumerate(values):
            if isinstance(v, list):
                out[i, : len(v)] = _numbers(v)
        return out
    arr = np.empty(len(values), dtype=object)
    arr[:] = values
    return arr


def _decode(payloads: list[bytes]) -> tuple[list[dict], list[int]]:
    """JSON objects of a batch in one parse (orjson: ~4x faster than ``json`` on these
    float-heavy batches); on failure one by one (lenient ``json``, which also takes NaN
    tokens), skipping the bad ones."""
    try:
        objects = orjson.loads(b"[" + b",".join(payloads) + b"]")
        if len(objects) == len(payloads) and all(isinstance(o, dict) for o in objects):
            return objects, list(range(len(payloads)))
    except (ValueError, UnicodeDecodeError):
        pass
    objects, keep = [], []
    for i, p in enumerate(payloads):
        try:
            o = json.loads(p)
        except (ValueError, UnicodeDecodeError):
            continue
        if isinstance(o, dict):
            objects.append(o)
            keep.append(i)
    return objects, keep


@cache
def schema_kinds(key: str) -> dict[str, set[str]]:
    """Field -> JSON types its schema allows, for a topic this version knows (else empty)."""
    record_type = record_type_for_key(key)
    if record_type is None:
        return {}
    properties = json.loads(record_type.schema_bytes()).get("properties", {})
    kinds = {}
    for name, prop in properties.items():
        kind = prop.get("type")
        kinds[name] = set(kind) if isinstance(kind, list) else {kind}
    return kinds


def _all_text(col: np.ndarray) -> bool:
    return all(v is None or isinstance(v, str) for v in col.tolist())


def _conform(series: Series, odd: Counter[str]) -> str | None:
    """Columns of a topic in the types its schema gives (a topic this version does not know:
    the types of its first sample), whatever another writer (or a hand-edited file) put there:
    a number that came as a string is NaN, a mode that came as a number is None. ``odd``
    counts the values already read as missing in numeric columns. What had to be changed is
    one line for the channel, not raised downstream."""
    wrong: dict[str, tuple[int, str]] = {}
    kinds_of = schema_kinds(series.key)
    for name, kinds in kinds_of.items():
        col = series.columns.get(name)
        if col is None:
            continue
        numeric = bool(kinds & {"number", "integer", "boolean"})
        if numeric and (col.dtype == object or col.ndim != 1):
            numbers = _numbers(col) if col.ndim == 1 else np.full(col.shape[0], np.nan)
            count = int(np.sum(~np.isfinite(numbers))) - sum(v is None for v in col.tolist())
            series.columns[name] = numbers
        elif "string" in kinds and col.dtype != object:
            count = int(np.sum(np.isfinite(col))) if col.ndim == 1 else len(col)
            series.columns[name] = np.full(col.shape[0], None, dtype=object)
        elif "string" in kinds and col.ndim == 1:
            values = col.tolist()
            count = sum(v is not None and not isinstance(v, str) for v in values)
            if count:
                col[:] = [v if isinstance(v, str) else None for v in values]
        elif "array" in kinds and col.ndim != 2 and not _all_text(col):
            count = sum(v is not None for v in col.tolist())
            series.columns[name] = np.full((col.shape[0], 0), np.nan)
        else:
            count = 0
        count += odd.get(name, 0) if numeric else 0
        if count > 0:
            wrong[name] = (count, "/".join(sorted(k for k in kinds if k != "null")))
    for name, count in odd.items():
        if name not in kinds_of and count > 0:
            wrong[name] = (count, "number")
    if not wrong:
        return None
    whose = "the schema's" if kinds_of else "its first sample's"
    listed = ", ".join(
        f"{n} values of {name} (expected {kind})" for name, (n, kind) in wrong.items()
    )
    return f"{series.key}: values not of {whose} type, read as missing: {listed}"


def _no_names(x: np.ndarray) -> np.ndarray:
    out = np.empty(x.shape[0], dtype=object)
    out[:] = [""] * x.shape[0]
    return out


def _merge(key: str, parts: list[_Part]) -> Series:
    """One Series from a channel's parts in file order, sorted by t."""
    n = [p.log_time.size for p in parts]
    names = list(dict.fromkeys(name for p in parts for name in p.columns))
    columns = {}
    for name in names:
        pieces = [p.columns.get(name) for p in parts]
        if any(x is not None and x.dtype == object for x in pieces):
            # names in some parts, only empty lists (a 0-wide array) in others: empty names
            pieces = [_no_names(x) if x is not None and x.ndim == 2 else x for x in pieces]
        like = next(x for x in pieces if x is not None)
        if like.ndim == 2:
            width = max(x.shape[1] for x in pieces if x is not None)
            pieces = [_pad(x, k, width) for x, k in zip(pieces, n, strict=True)]
        else:
            fill = np.nan if like.dtype != object else None
            pieces = [
                x if x is not None else np.full(k, fill, like.dtype)
                for x, k in zip(pieces, n, strict=True)
            ]
        columns[name] = np.concatenate(pieces)
    log_time = np.concatenate([p.log_time for p in parts])
    publish = np.concatenate([p.publish_time for p in parts])
    t = columns.pop("t", None)
    sim_time = True
    if t is None or t.dtype == object or np.isnan(t).all():
        t = publish * 1e-9
        sim_time = not np.array_equal(publish, log_time)  # the recorder's stand-in
    if t.size > 1 and np.any(np.diff(t) < 0):
        order = np.argsort(t, kind="stable")
        t, log_time = t[order], log_time[order]
        columns = {k: v[order] for k, v in columns.items()}
    return Series(key, t, log_time * 1e-9, columns, sim_time)


def _pad(x: np.ndarray | None, n: int, width: int) -> np.ndarray:
    out = np.full((n, width), np.nan)
    if x is not None:
        out[:, : x.shape[1]] = x
    return out


# --- chunk decoding (runs in worker processes for big files) ----------------------------


@dataclass
class _Decoded:
    """What a run of chunks held: parts by channel id, the channels declared, damage."""

    parts: dict[int, _Part]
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
        self.columns: dict[int, _Columns] = {}
        self.pending: dict[int, tuple[list, list, list]] = {}

    def message(self, channel_id: int, log_time: int, publish_time: int, data: bytes) -> None:
        entry = self.pending.get(channel_id)
        if entry is None:
            entry = self.pending[channel_id] = ([], [], [])
        entry[0].append(data)
        entry[1].append(log_time)
        entry[2].append(publish_time)

    def flush(self) -> None:
        for channel_id, (payloads, log_times, publish_times) in self.pending.items():
            cols = self.columns.get(channel_id)
            if cols is None:
                cols = self.columns[channel_id] = _Columns()
            cols.add(payloads, log_times, publish_times)
        self.pending = {}

    def parts(self) -> dict[int, _Part]:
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
    parts: dict[int, list[_Part]] = {}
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
            series[channel.topic] = merged = _merge(channel.topic, plist)
            problem = _conform(merged, sum((pt.odd for pt in plist), Counter()))
            if problem:
                problems.append(problem)
    if orphans:
        problems.append(f"{orphans} messages on undeclared channels; skipped")
    return LogData(p, series, scan.metadata, problems, scan.finished)
