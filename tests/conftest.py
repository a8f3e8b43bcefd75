"""Test-session setup that must come before any test module imports pymavlink."""

import os

# mavutil chooses its dialect when first imported: MAVLink 2, as every part here speaks.
os.environ["MAVLINK20"] = "1"

import pytest  # noqa: E402

from tools.stack import Stack  # noqa: E402


@pytest.fixture
def stack(tmp_path):
    """A stack of real processes on its own instance; every process stopped afterwards."""
    s = Stack(tmp_path)
    yield s
    s.close()
