"""mcap's Writer with a cheaper ``add_message``: the recorder's hot path.

mcap's own ``add_message`` builds a Message record object and writes it field by field (five
struct packs, a seek back for the length): ~3.5 us per message here, ~4 us inside a lockstep
run, the largest cost of recording it. ``ChunkWriter.add_messages`` writes the same records with
one struct pack each into the same chunk (~1 us), keeps the same message indexes and statistics,
and leaves everything else (schemas, channels, chunks, compression, summary, indexes) to mcap.
Its files are byte-identical to mcap's (tests/unit/groundstation/test_mcap_writer.py).

It reaches into two private attributes of mcap's Writer (its statistics and its chunk builder).
Where an mcap release no longer has them, the Writer keeps its own ``add_message``: slower,
never wrong.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from typing import Any

from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import Writer

_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
"""Opcode, record length, channel id, sequence, log time, publish time (MCAP Message)."""
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
_NO_TIME = 2**64


class ChunkWriter(Writer):
    """An mcap Writer (chunked) whose ``add_message`` costs a fraction of the original's."""

    def __init__(self, output: Any, **kwargs: Any) -> None:
        super().__init__(output, **kwargs)
        self._chunk_size = kwargs.get("chunk_size", 1024 * 1024)
        stats = getattr(self, "_Writer__statistics", None)
        builder = getattr(self, "_Writer__chunk_builder", None)
        finalize = getattr(self, "_Writer__maybe_finalize_chunk", None)
        records = getattr(builder, "record_writer", None)
        usable = (
            stats is not None
            and finalize is not None
            and records is not None
            and hasattr(stats, "channel_message_counts")
            and hasattr(builder, "message_indices")
        )
        self.fast = usable
        """False when this mcap release's Writer is not the one this was written against."""
        if usable:
            self._stats, self._builder, self._maybe_finalize = stats, builder, finalize

    def add_message(
        self,
        channel_id: int,
        log_time: int,
        data: bytes,
        publish_time: int,
        sequence: int = 0,
    ) -> None:
        """Add one message to the open chunk (the same record mcap's Writer would write)."""
        self.add_messages(((channel_id, log_time, data, publish_time, sequence),))

    def add_messages(self, messages: Iterable[tuple[int, int, bytes, int, int]]) -> None:
        """Add (channel id, log time, data, publish time, sequence) messages in order: the
        file is the one ``add_message`` on each would give, at a fraction of the cost.

        The times and counts are kept in locals and settled into mcap's statistics and chunk
        builder before a chunk is closed and at the end (min and max merge in any order)."""
        if not self.fast:
            for message in messages:
                super().add_message(*message)
            return
        stats, builder, chunk_size = self._stats, self._builder, self._chunk_size
        counts, indices = stats.channel_message_counts, builder.message_indices
        pack, head = _MESSAGE_HEAD.pack, Opcode.MESSAGE
        buffer = builder.record_writer
        write = buffer.write
        offset = buffer.count
        appenders: dict[int, Any] = {}
        n, lo, hi = 0, _NO_TIME, -1
        for channel_id, log_time, data, publish_time, sequence in messages:
            if log_time < lo:
                lo = log_time
            if log_time > hi:
                hi = log_time
            counts[channel_id] += 1
            append = appenders.get(channel_id)
            if append is None:
                index = indices.get(channel_id)
                if index is None:
                    index = indices[channel_id] = MessageIndex(channel_id, [])
                append = appenders[channel_id] = index.records.append
            append((log_time, offset))
            length = _MESSAGE_FIELDS + len(data)
            write(pack(head, length, channel_id, sequence, log_time, publish_time) + data)
            offset += 9 + length
            n += 1
            if offset > chunk_size:
                self._settle(n, lo, hi)
                self._maybe_finalize()
                appenders.clear()
                offset = buffer.count
                n, lo, hi = 0, _NO_TIME, -1
        if n:
            self._settle(n, lo, hi)

    def _settle(self, n: int, lo: int, hi: int) -> None:
        """Count ``n`` messages logged between ``lo`` and ``hi`` in the file's statistics and
        the open chunk, as mcap's ``add_message`` would have one by one."""
        stats, builder = self._stats, self._builder
        if stats.message_count == 0 or lo < stats.message_start_time:
            stats.message_start_time = lo
        stats.message_end_time = max(stats.message_end_time, hi)
        stats.message_count += n
        if builder.num_messages == 0 or lo < builder.message_start_time:
            builder.message_start_time = lo
        builder.message_end_time = max(builder.message_end_time, hi)
        builder.num_messages += n
