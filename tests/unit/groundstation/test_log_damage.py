"""Damaged recordings, in process: every cut of a real recording recovers exactly the whole
chunks before it, and the log commands give a result or one ``error:`` line for every cut and
for a bit flipped in every chunk, never a traceback (the command lines themselves on a few
damaged files: tests/process/test_log_commands.py)."""

from __future__ import annotations

import io
import random
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

from auvlink.cli import run_main
from groundstation.logreview.reader import MAGIC, OP_CHUNK, LogError, RecordWalk
from groundstation.logreview.recover import recover
from groundstation.main import build_parser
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


# --- the fuzz of the log commands ---------------------------------------------------------

RANDOM_CUTS = 20
CHUNK_FIELDS = (1, 5, 9, 17, 25, 29, 33, 37, 45, 49)
"""Byte offsets in a chunk record of its fields: the record's length, then start and end
time, uncompressed size, CRC, the compression's length and name ("zstd"), the records' length
and the first of the records."""


def record_boundaries(path: Path) -> list[int]:
    """Where each run of top-level records of one kind starts, and where the file ends."""
    size = path.stat().st_size
    starts, last_op = [], None
    with open(path, "rb") as f:
        for offset, op, _ in RecordWalk(f, size):
            if op != last_op:
                starts.append(offset)
            last_op = op
    return [*starts, size]


def damaged_copies(path: Path, folder: Path) -> list[Path]:
    """Cuts around every run of records and at random bytes; one bit flipped in each field of
    every chunk and in the middle of its records."""
    content = path.read_bytes()
    cuts = {b + d for b in record_boundaries(path) for d in (-1, 0, 1, 9)}
    cuts |= set(random.Random(22).sample(range(len(content)), RANDOM_CUTS))
    copies = []
    for cut in sorted(c for c in cuts if 0 <= c < len(content)):
        copies.append(folder / f"cut-{cut}.mcap")
        copies[-1].write_bytes(content[:cut])
    with open(path, "rb") as f:
        chunks = [(o, n) for o, op, n in RecordWalk(f, len(content)) if op == OP_CHUNK]
    for offset, length in chunks:
        for at in [offset + k for k in CHUNK_FIELDS] + [offset + 9 + length // 2]:
            flipped = bytearray(content)
            flipped[at] ^= 0x10
            copies.append(folder / f"flip-{at}.mcap")
            copies[-1].write_bytes(bytes(flipped))
    return copies


@pytest.fixture(scope="module")
def damaged(bus_log, tmp_path_factory) -> list[Path]:
    return damaged_copies(bus_log, tmp_path_factory.mktemp("damaged"))


@pytest.fixture(scope="module")
def parser():
    return build_parser()


def log_command(parser, *argv: object) -> tuple[int, str, str]:
    """``groundstation log ...`` in process: the status and what it printed."""
    args = parser.parse_args(["log", *map(str, argv)])
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        status = run_main("groundstation", lambda: args.func(args), runs_until_stopped=False)
    return status, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("command", ["summary", "export", "recover"])
def test_a_damaged_recording_gives_a_result_or_one_error_line(parser, damaged, command, tmp_path):
    """Plot reads as export does and then only draws (seconds a file): its command line runs
    on a few of these files in tests/process/test_log_commands.py."""
    assert len(damaged) > 80
    wrong = []
    for path in damaged:
        output = ["-o", tmp_path / path.stem] if command != "summary" else []
        try:
            status, out, err = log_command(parser, command, path, *output)
        except Exception as exc:  # what a user would see as a traceback
            wrong.append(f"{path.name}: {type(exc).__name__}: {exc}")
            continue
        lines = err.splitlines()
        if status == 2:
            if len(lines) != 1 or not lines[0].startswith("groundstation: error: "):
                wrong.append(f"{path.name}: status 2 with {err!r}")
        elif status != 0 or not all(w.startswith("groundstation: warning: ") for w in lines):
            wrong.append(f"{path.name}: status {status} with {err!r}")
        elif command != "export" and not out:  # export of a file with no messages: no CSV
            wrong.append(f"{path.name}: status 0 and no result")
    assert not wrong, "\n".join(wrong)
