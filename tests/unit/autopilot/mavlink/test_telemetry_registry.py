"""The telemetry package refuses, at import, a message that two modules declare."""

import importlib
import shutil
import sys
from pathlib import Path

import pytest

from autopilot.mavlink import telemetry

PACKAGE = Path(telemetry.__file__).parent


@pytest.fixture
def copy_of_the_package(tmp_path, monkeypatch):
    """The telemetry package copied as ``telemetry_copy``, importable, forgotten afterwards."""
    shutil.copytree(
        PACKAGE, tmp_path / "telemetry_copy", ignore=shutil.ignore_patterns("__pycache__")
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path / "telemetry_copy"
    for name in [n for n in sys.modules if n.split(".")[0] == "telemetry_copy"]:
        del sys.modules[name]


def test_the_copy_imports_with_every_message(copy_of_the_package):
    assert set(importlib.import_module("telemetry_copy").MODULES) == set(telemetry.MODULES)


def test_a_message_declared_twice_is_an_error_at_import(copy_of_the_package):
    shutil.copy(copy_of_the_package / "attitude.py", copy_of_the_package / "yaw.py")
    with pytest.raises(ImportError, match="ATTITUDE has two modules"):
        importlib.import_module("telemetry_copy")
    assert "telemetry_copy" not in sys.modules
