"""The commands' contract for wrong command lines: one `error:` line on stderr, status 2,
nothing started (errors are one clear line and a non-zero exit)."""

from __future__ import annotations

import io
import subprocess
import sys
import time
from pathlib import Path

import pytest

from auvlink.cli import StatusLine

BIN = Path(sys.executable).parent


@pytest.mark.parametrize(
    ("command", "needle"),
    [
        (["sitl", "--port", "99999"], "port 99999 is not a UDP port"),
        (["sitl", "--port", "-1"], "port -1 is not a UDP port"),
        (["sitl", "--instance", "99999"], "is not a UDP port"),
        (["sitl", "--zenoh-endpoint", "garbage"], "not a Zenoh endpoint"),
        (["autopilot", "--udp", "--zenoh-endpoint", "garbage"], "not a Zenoh endpoint"),
        (["autopilot", "--udp", "--state-dir", "/proc/no-such/dir"], "state directory"),
        (["autopilot", "--udp", "127.0.0.1:99999"], "99999"),
        (["groundstation", "record", "-o", "x.mcap", "--zenoh-endpoint", "x"], "Zenoh endpoint"),
        (["groundstation", "--connect", "udpin:127.0.0.1:9", "mode", "foo"], "unknown mode 'foo'"),
    ],
)
def test_a_wrong_command_line_is_one_error_line_and_status_2(tmp_path, command, needle):
    done = subprocess.run(
        [str(BIN / command[0]), *command[1:]],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and lines[0].startswith(f"{command[0]}"), lines
    assert "error: " in lines[0]
    assert needle in lines[0]
    assert not list(tmp_path.iterdir())  # nothing written


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_status_line_shows_on_a_terminal_what_long_work_does_and_clears_itself():
    terminal = _Terminal()
    with StatusLine("reading big.mcap", stream=terminal) as status:
        time.sleep(1.2)
        status.update("plotting")
        time.sleep(0.7)
    out = terminal.getvalue()
    assert "reading big.mcap (1 s)" in out and "plotting (" in out
    assert out.endswith("\r\033[K")  # the line is gone: what follows starts clean


def test_the_status_line_says_nothing_into_a_pipe_or_a_file():
    piped = io.StringIO()
    with StatusLine("reading big.mcap", stream=piped):
        time.sleep(0.7)
    assert piped.getvalue() == ""
