"""Every client test flies against a stack of its own: sitl in lockstep and the autopilot."""

import pytest


@pytest.fixture
def stack(stack):
    """The session's stack fixture (its own instance) with its two processes started."""
    stack.sitl("--lockstep")
    stack.autopilot()
    return stack
