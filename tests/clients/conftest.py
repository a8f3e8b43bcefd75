"""Every client test flies against a stack of its own: sitl in lockstep and the autopilot."""

import pytest

from tools.stack import Stack


@pytest.fixture
def stack(stack):
    """The session's stack fixture (its own instance) with its two processes started."""
    stack.sitl("--lockstep")
    stack.autopilot()
    return stack


@pytest.fixture
def generic_stack(tmp_path):
    """The generic identity, for clients that speak only PX4's modes (MAVSDK's missions)."""
    s = Stack(tmp_path)
    s.sitl("--lockstep")
    s.autopilot("--identity", "generic")
    yield s
    s.close()
