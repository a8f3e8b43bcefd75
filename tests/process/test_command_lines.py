"""The commands' contract for wrong command lines: one `error:` line on stderr, status 2,
nothing started and nothing written."""

from __future__ import annotations

import pytest

from tests.support.processes import run
from tests.support.vehicle_end import free_udp_port

WRONG = [
    (["sitl", "--port", "99999"], "port 99999 is not a UDP port"),
    (["sitl", "--port", "-1"], "port -1 is not a UDP port"),
    (["sitl", "--instance", "99999"], "is not a UDP port"),
    (["sitl", "--port", "{free_port}", "--zenoh-endpoint", "garbage"], "not a Zenoh endpoint"),
    (["sitl", "--port", "{free_port}", "--nav", "perfect"], "invalid choice: 'perfect'"),
    (["sitl", "--port", "{free_port}", "--origin", "95,10"], "latitude must be within"),
    (["sitl", "--port", "{free_port}", "--origin", "36.7"], "origin must be LAT,LON"),
    (["sitl", "--port", "{free_port}", "--position-noise", "0.1"], "needs --nav ideal"),
    (["autopilot", "--udp", "--state-dir", "{state}", "--zenoh-endpoint", "x"], "Zenoh endpoint"),
    (["autopilot", "--udp", "--state-dir", "/proc/no-such/dir"], "state directory"),
    (["autopilot", "--udp", "127.0.0.1:99999"], "99999"),
    (["autopilot", "--udp", "--origin", "36.7"], "origin must be LAT,LON"),
    (["autopilot", "--udp", "--origin", "36.7,-122.1,5"], "origin must be LAT,LON"),
    (["autopilot", "--udp", "--origin", "north,west"], "origin must be two numbers"),
    (["autopilot", "--udp", "--origin", "95,10"], "latitude must be within"),
    (["autopilot", "--udp", "--origin", "nan,10"], "latitude must be within"),
    (["autopilot", "--udp", "--origin", "36.7,190"], "longitude must be within"),
    (["groundstation", "record", "-o", "x.mcap", "--zenoh-endpoint", "x"], "Zenoh endpoint"),
    (["groundstation", "--connect", "udpin:127.0.0.1:{free_port}", "mode", "foo"], "'foo'"),
]


@pytest.mark.parametrize(("command", "needle"), WRONG, ids=[" ".join(c) for c, _ in WRONG])
def test_a_wrong_command_line_is_one_error_line_and_status_2(
    tmp_path, tmp_path_factory, command, needle
):
    """Ports are free ones, and the state directory a temporary one, where the command would
    use them before it finds the mistake (never instance 0's, which a user may be flying)."""
    state = tmp_path_factory.mktemp("state")
    name, *args = (a.format(free_port=free_udp_port(), state=state) for a in command)
    done = run(name, *args, timeout=60, cwd=tmp_path)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and lines[0].startswith(name), lines
    assert "error: " in lines[0] and needle in lines[0]
    assert not list(tmp_path.iterdir())  # nothing written
