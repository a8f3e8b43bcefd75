"""Recordings shared by the log-review tests of this folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.logs import record_bus_log


@pytest.fixture(scope="session")
def bus_log(tmp_path_factory) -> Path:
    """A small real recording (tests/support/logs.py), made once for the session."""
    return record_bus_log(tmp_path_factory.mktemp("logs") / "bus.mcap")
