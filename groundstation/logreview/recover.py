"""Rebuild a whole, finished MCAP file from a killed or damaged recording.

``make_reader`` cannot read a file without its summary, so the records are taken in order by
the log reader's walk (``RecordWalk``: whole records only, so a cut costs only the cut record),
each parsed by mcap's record classes from its own bytes (chunks broken up one at a time, so
that one bad chunk or record costs only itself), and written again by mcap's Writer, which adds
the indexes, statistics and summary. Everything up to the first cut record is kept.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from mcap.writer import CompressionType, Writer

from groundstation.logreview.reader import MAGIC, LogError, RecordWalk, read_record
from groundstation.mcap_writer import ChunkWriter


@dataclass
class RecoverResult:
    """What went into the rebuilt file and what could not be saved."""

    output: Path
    messages: int = 0
    channels: int = 0
    metadata: int = 0
    skipped_chunks: int = 0
    orphan_messages: int = 0
    was_finished: bool = False
    stopped: str = ""
    problems: list[str] = field(default_factory=list)


class _Rebuilder:
    """Re-registers schemas and channels (new ids) and copies messages and metadata."""

    def __init__(self, writer: Writer, result: RecoverResult) -> None:
        self.writer = writer
        self.result = result
        self.schemas: dict[int, int] = {0: 0}
        self.pending_schemas: dict[int, Schema] = {}
        self.channels: dict[int, int] = {}

    def record(self, record: object) -> None:
        if isinstance(record, Message):
            channel_id = self.channels.get(record.channel_id)
            if channel_id is None:
                self.result.orphan_messages += 1
                return
            self.writer.add_message(
                channel_id, record.log_time, record.data, record.publish_time, record.sequence
            )
            self.result.messages += 1
        elif isinstance(record, Schema):
            self.pending_schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            if record.id not in self.channels:
                self.channels[record.id] = self.writer.register_channel(
                    record.topic,
                    record.message_encoding,
                    self._schema(record.schema_id),
                    dict(record.metadata),
                )
                self.result.channels += 1
        elif isinstance(record, Metadata):
            self.writer.add_metadata(record.name, dict(record.metadata))
            self.result.metadata += 1
        elif isinstance(record, Attachment):
            self.writer.add_attachment(
                record.create_time, record.log_time, record.name, record.media_type, record.data
            )

    def _schema(self, old_id: int) -> int:
        if old_id not in self.schemas:
            schema = self.pending_schemas.get(old_id)
            if schema is None:
                self.result.problems.append(f"schema {old_id} is missing; channel kept without")
                self.schemas[old_id] = 0
            else:
                self.schemas[old_id] = self.writer.register_schema(
                    schema.name, schema.encoding, schema.data
                )
        return self.schemas[old_id]


def default_output(path: Path) -> Path:
    """``run.mcap`` -> ``run.recovered.mcap``."""
    return path.with_name(path.stem + ".recovered" + (path.suffix or ".mcap"))


def recover(path: str | Path, output: str | Path | None = None) -> RecoverResult:
    """Write ``output`` (default ``<name>.recovered.mcap``) from what ``path`` holds.

    Raises LogError if the input cannot be read at all or the output would overwrite it.
    """
    src = Path(path)
    dst = Path(output) if output is not None else default_output(src)
    try:
        f = open(src, "rb")  # noqa: SIM115 - closed below
    except OSError as exc:
        raise LogError(f"{src}: {exc.strerror}") from None
    with f:
        size = os.fstat(f.fileno()).st_size
        if size == 0:
            raise LogError(f"{src}: empty file")
        if f.read(len(MAGIC)) != MAGIC:
            raise LogError(f"{src}: not an MCAP file")
        f.seek(0)
        if dst.exists() and os.path.samefile(src, dst):
            raise LogError("the output must be another file than the input")
        tmp = dst.with_name(dst.name + ".part")
        try:
            with open(tmp, "wb") as out:
                result = _rebuild(f, size, out, dst)
            tmp.replace(dst)
        except OSError as exc:
            raise LogError(f"cannot write {dst}: {exc.strerror}") from None
        finally:
            tmp.unlink(missing_ok=True)  # a failure or an interruption leaves no .part behind
    return result


_COPIED = {
    Opcode.HEADER: Header,
    Opcode.SCHEMA: Schema,
    Opcode.CHANNEL: Channel,
    Opcode.MESSAGE: Message,
    Opcode.CHUNK: Chunk,
    Opcode.METADATA: Metadata,
    Opcode.ATTACHMENT: Attachment,
}
"""The records copied; the rest (indexes, statistics, summary, footer) the Writer makes anew."""


def _rebuild(f: BinaryIO, size: int, out: BinaryIO, dst: Path) -> RecoverResult:
    """Copy the records of ``f`` (checked to start with the magic) into a new file ``out``."""
    result = RecoverResult(dst)
    walk = RecordWalk(f, size)
    records = _records(walk, f, result)
    writer = ChunkWriter(out, compression=CompressionType.ZSTD)
    first = next(records, None)
    header = first if isinstance(first, Header) else Header("", "")
    writer.start(header.profile, header.library or "recovered")
    rebuild = _Rebuilder(writer, result)
    if first is None:  # cut before its header: an empty, whole file
        result.stopped = "the input ends before its first record"
    elif not isinstance(first, Header):
        rebuild.record(first)
    for record in records:
        rebuild.record(record)
    writer.finish()
    result.was_finished = walk.finished
    if not walk.finished and not result.stopped:
        result.stopped = f"input ends in a cut record at byte {walk.end}"
    return result


def _records(walk: RecordWalk, f: BinaryIO, result: RecoverResult) -> Iterator[object]:
    """The copied records of the whole ones, in order; chunks broken up; damage skipped."""
    for offset, op, length in walk:
        kind = _COPIED.get(op)
        if kind is None:
            continue
        try:
            record = read_record(kind, f.read(length))
            inner = breakup_chunk(record, validate_crc=True) if kind is Chunk else [record]
        except Exception as exc:  # zstd/lz4 errors have no common base class
            if kind is Chunk:
                result.skipped_chunks += 1
                result.problems.append(f"a damaged chunk at byte {offset} was skipped ({exc})")
            else:
                result.problems.append(f"a damaged record at byte {offset} was skipped ({exc})")
            continue
        yield from inner
