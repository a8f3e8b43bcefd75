"""The recorder's MCAP writer writes exactly the bytes mcap's own Writer writes."""

from __future__ import annotations

import io

from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from groundstation.mcap_writer import ChunkWriter

TOPICS = ("auv/1/sim/truth", "auv/1/status", "auv/2/nav/estimate")

messages = st.lists(
    st.tuples(
        st.integers(0, len(TOPICS) - 1),
        st.integers(0, 2**63 - 1),
        st.binary(max_size=300),
        st.integers(0, 2**63 - 1),
        st.integers(0, 2**32 - 1),
        st.sampled_from(["none", "none", "none", "flush", "metadata"]),
    ),
    max_size=60,
)


def _write(
    cls: type[Writer],
    items: list,
    chunk_size: int,
    compression: CompressionType,
    batched: bool = False,
) -> bytes:
    """The file of ``items``; ``batched``: the messages between two other records are given
    to ``add_messages`` at once."""
    out = io.BytesIO()
    writer = cls(out, chunk_size=chunk_size, compression=compression)
    writer.start(profile="", library="test")
    schema = writer.register_schema("s", "jsonschema", b"{}")
    channels = [writer.register_channel(topic, "json", schema) for topic in TOPICS]
    batch = []
    for channel, log_time, data, publish_time, sequence, then in items:
        message = (channels[channel], log_time, data, publish_time, sequence)
        if batched:
            batch.append(message)
            if then == "none":
                continue
            writer.add_messages(batch)
            batch = []
        else:
            writer.add_message(*message)
        if then == "flush":
            writer.flush()
        elif then == "metadata":
            writer.add_metadata("m", {"k": "v"})
    if batch:
        writer.add_messages(batch)
    writer.finish()
    return out.getvalue()


def test_the_fast_path_is_taken_with_the_installed_mcap():
    assert ChunkWriter(io.BytesIO()).fast


@settings(max_examples=150, deadline=None)
@given(
    messages,
    st.sampled_from([1, 200, 1024 * 1024]),
    st.sampled_from([CompressionType.NONE, CompressionType.ZSTD, CompressionType.LZ4]),
    st.booleans(),
)
def test_files_are_byte_identical_to_mcaps_own(items, chunk_size, compression, batched):
    ours = _write(ChunkWriter, items, chunk_size, compression, batched)
    assert ours == _write(Writer, items, chunk_size, compression)
    got = [
        (ch.topic, m.log_time, m.data, m.publish_time, m.sequence)
        for _, ch, m in make_reader(io.BytesIO(ours)).iter_messages(log_time_order=False)
    ]
    assert got == [(TOPICS[c], lt, d, pt, s) for c, lt, d, pt, s, _ in items]


def test_without_chunking_it_falls_back_to_mcaps_add_message():
    items = [(0, 5, b"{}", 5, 1, "none"), (1, 3, b"[]", 3, 2, "none")]
    plain = io.BytesIO()
    writer = ChunkWriter(plain, use_chunking=False)
    assert not writer.fast
    writer.start()
    schema = writer.register_schema("s", "jsonschema", b"{}")
    channel = writer.register_channel("t", "json", schema)
    writer.add_messages([(channel, lt, data, pt, seq) for _, lt, data, pt, seq, _ in items])
    writer.finish()
    stats = make_reader(io.BytesIO(plain.getvalue())).get_summary().statistics
    assert stats.message_count == 2 and stats.message_start_time == 3
