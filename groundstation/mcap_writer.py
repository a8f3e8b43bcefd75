"""mcap's Writer with a cheaper ``add_message``: the recorder's hot path.

mcap's own ``add_message`` builds a Message record object and writes it field by field (five
struct packs, a seek back for the length): ~3 us per message here, ~5 us inside a lockstep run,
the largest cost of recording it. ``ChunkWriter.add_message`` writes the same record with one
struct pack into the same chunk, keeps the same message index and statistics, and leaves
everything else (schemas, channels, chunks, compression, summary, indexes) to mcap. Its files are
byte-identical to mcap's (tests/test_mcap_writer.py).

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
_MESSAGE_RECORD = 1 + 8 + _MESSAGE_FIELDS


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
        file is the one ``add_message`` on each would give, at a fraction of the cost."""
        if not self.fast:
            for message in messages:
                super().add_message(*message)
            return
        stats, builder, chunk_size = self._stats, self._builder, self._chunk_size
        counts, indices = stats.channel_message_counts, builder.message_indices
        pack, head = _MESSAGE_HEAD.pack, Opcode.MESSAGE
        records = builder.record_writer
        write = records.write
        for channel_id, log_time, data, publish_time, sequence in messages:
            if stats.message_count == 0 or log_time < stats.message_start_time:
                stats.message_start_time = log_time
            if log_time > stats.message_end_time:
                stats.message_end_time = log_time
            counts[channel_id] += 1
            stats.message_count += 1
            if builder.num_messages == 0 or log_time < builder.message_start_time:
                builder.message_start_time = log_time
            if log_time > builder.message_end_time:
                builder.message_end_time = log_time
            offset = records.count
            index = indices.get(channel_id)
            if index is None:
                index = indices[channel_id] = MessageIndex(channel_id, [])
            index.records.append((log_time, offset))
            builder.num_messages += 1
            write(
                pack(
                    head, _MESSAGE_FIELDS + len(data), channel_id, sequence, log_time, publish_time
                )
            )
            write(data)
            if offset + _MESSAGE_RECORD + len(data) > chunk_size:
                self._maybe_finalize()
