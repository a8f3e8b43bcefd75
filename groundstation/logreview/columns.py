"""One channel's messages as typed columns: the JSON decoding of the log reader.

A batch of payloads (one channel's messages of one chunk) is parsed in one orjson call; its
numeric fields become float columns in one numpy conversion, the others object or 2-D float
columns. Values that do not fit (another writer's file, a hand-edited one) are read as missing
and reported once per channel with a count, against the topic's schema where this version
knows the topic.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache
from itertools import chain
from operator import itemgetter

import numpy as np
import orjson

from auvlink.topics import parse_key, record_type_for_key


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
class Part:
    """One channel's messages from a run of records, as arrays (what a worker returns)."""

    log_time: np.ndarray
    publish_time: np.ndarray
    columns: dict[str, np.ndarray]
    bad: int
    odd: Counter[str]
    """Field -> values read as missing in a numeric column: strings, arrays, objects."""


class Columns:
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

    def part(self) -> Part:
        columns = {k: np.concatenate(v) for k, v in self.numeric.items()}
        columns |= {k: _other_column(v) for k, v in self.other.items()}
        return Part(_ints(self.log_times), _ints(self.publish_times), columns, self.bad, self.odd)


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


def conform(series: Series, odd: Counter[str]) -> str | None:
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


def merge(key: str, parts: list[Part]) -> Series:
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
