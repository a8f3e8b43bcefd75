"""The status line of long work (the commands' error contract as processes:
tests/process/test_command_lines.py)."""

from __future__ import annotations

import io
import re
import threading
import time

from auvlink.cli import StatusLine
from tests.support.bus import wait_for


class _Terminal(io.StringIO):
    """A terminal the status thread writes to while the test reads it."""

    def __init__(self) -> None:
        super().__init__()
        self.lock = threading.Lock()

    def isatty(self) -> bool:
        return True

    def write(self, text: str) -> int:
        with self.lock:
            return super().write(text)

    def text(self) -> str:
        with self.lock:
            return self.getvalue()


def _seconds_shown(out: str, text: str) -> list[int]:
    return [int(s) for s in re.findall(rf"{re.escape(text)} \((\d+) s\)", out)]


def test_the_status_line_shows_on_a_terminal_what_long_work_does_and_clears_itself():
    terminal = _Terminal()
    with StatusLine("reading big.mcap", stream=terminal) as status:
        assert wait_for(
            lambda: max(_seconds_shown(terminal.text(), "reading big.mcap"), default=0) >= 1, 30
        )
        status.update("plotting")
        assert wait_for(lambda: _seconds_shown(terminal.text(), "plotting"), 30)
    out = terminal.text()
    shown = _seconds_shown(out, "reading big.mcap") + _seconds_shown(out, "plotting")
    assert shown == sorted(shown)  # the time since the start, on one clock
    assert out.endswith("\r\033[K")  # the line is gone: what follows starts clean


def test_the_status_line_says_nothing_into_a_pipe_or_a_file():
    piped = io.StringIO()
    with StatusLine("reading big.mcap", stream=piped):
        time.sleep(0.7)  # longer than the line's period: a terminal would have had one
    assert piped.getvalue() == ""
