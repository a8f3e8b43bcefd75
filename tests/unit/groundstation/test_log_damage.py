"""Damaged recordings, in process: every cut of a real recording recovers exactly the whole
chunks before it, and the log commands give a result or one ``error:`` line for every cut and
for a bit flipped in every chunk, never a traceback (the command lines themselves on a few
damaged files: tests/process/test_log_commands.py)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

from groundstation.logreview.reader import MAGIC, LogError
from groundstation.logreview.recover import recover
from tests.support.logs import chunk_messages


def messages_of(path: Path) -> list[tuple[str, int, int, bytes]]:
    """Topic, log time, sequence and payload of each message, in file order, by mcap's reader."""
    with open(path, "rb") as f:
        return [
            (channel.topic, m.log_time, m.sequence, m.data)
            for _, channel, m in make_reader(f).iter_messages(log_time_order=False)
        ]


class Recording:
    """A real recording's bytes, its messages and its chunks (end byte, message count)."""

    def __init__(self, path: Path) -> None:
        self.content = path.read_bytes()
        self.messages = messages_of(path)
        self.chunks = [(end, len(messages)) for end, messages in chunk_messages(path)]

    def __repr__(self) -> str:  # what a failing example prints: not the whole file
        return f"Recording({len(self.content)} bytes, chunks ending at {self.chunks})"


@pytest.fixture(scope="module")
def whole(bus_log) -> Recording:
    return Recording(bus_log)


@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_every_cut_recovers_exactly_the_whole_chunks_before_it(whole, data):
    content, all_messages, chunks = whole.content, whole.messages, whole.chunks
    cut = data.draw(st.integers(min_value=0, max_value=len(content)), label="cut")
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "cut.mcap", Path(tmp) / "whole.mcap"
        src.write_bytes(content[:cut])
        if cut < len(MAGIC):
            with pytest.raises(LogError):
                recover(src, dst)
            return
        result = recover(src, dst)
        kept = sum(n for end, n in chunks if end <= cut)
        assert result.messages == kept
        assert messages_of(dst) == all_messages[:kept]
        assert result.was_finished == (cut >= len(content) - len(MAGIC))  # the footer is whole
