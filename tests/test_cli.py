"""The commands' contract for wrong command lines: one `error:` line on stderr, status 2,
nothing started (INTERFACES.md: errors are one clear line and a non-zero exit)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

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
