"""Test-session setup: the MAVLink dialect, the layers and their timeouts, the skip policy.

Layers follow the folders: ``tests/unit`` (no processes), ``tests/process`` (real sitl,
autopilot and groundstation processes), ``tests/clients`` (MAVProxy and MAVSDK against the
processes). Each test gets the marker of its layer and, unless it sets its own, the layer's
timeout. A skipped test fails the run unless it is marked ``optional`` with its reason: a
test that quietly stops running is a test that stopped protecting anything.
"""

import os

# mavutil chooses its dialect when first imported: MAVLink 2, as every part here speaks.
os.environ["MAVLINK20"] = "1"

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from tests.support.logs import write_synthetic  # noqa: E402
from tools.stack import Stack  # noqa: E402

HERE = Path(__file__).parent

# Hypothesis's per-example deadline is a wall-clock assertion, and these machines swing 3-4x
# in speed: examples are bounded by the layer's timeout instead.
settings.register_profile("house", deadline=None)
settings.load_profile("house")
LAYER_TIMEOUT_S = {"unit": 60, "process": 240, "clients": 300}
"""Per test, in wall-clock seconds: a hang ends as a failure, not as a stuck CI job."""


def pytest_configure(config: pytest.Config) -> None:
    for layer in LAYER_TIMEOUT_S:
        config.addinivalue_line("markers", f"{layer}: a test of the {layer} layer")
    config.addinivalue_line(
        "markers", "optional(reason): a test that may skip, for the reason given"
    )


def _layer(path: Path) -> str:
    parts = path.relative_to(HERE).parts
    if parts[0] not in LAYER_TIMEOUT_S:
        raise pytest.UsageError(f"{path}: tests live in tests/unit, tests/process or tests/clients")
    return parts[0]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        layer = _layer(Path(item.fspath))
        item.add_marker(getattr(pytest.mark, layer))
        if item.get_closest_marker("timeout") is None:
            item.add_marker(pytest.mark.timeout(LAYER_TIMEOUT_S[layer]))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and not hasattr(report, "wasxfail"):
        marker = item.get_closest_marker("optional")
        if marker is None or not (marker.args or marker.kwargs.get("reason")):
            report.outcome = "failed"
            report.longrepr = (
                f"{item.nodeid} skipped ({report.longrepr[-1] if report.longrepr else ''}) "
                "without being marked optional with a reason"
            )


def pytest_collectreport(report: pytest.CollectReport) -> None:
    if report.skipped:
        report.outcome = "failed"
        report.longrepr = f"{report.nodeid}: a whole module skipped; mark its tests optional"


@pytest.fixture
def stack(tmp_path):
    """A stack of real processes on its own instance; every process stopped afterwards."""
    s = Stack(tmp_path)
    yield s
    s.close()


@pytest.fixture(scope="session")
def synthetic_log(tmp_path_factory) -> Path:
    """The synthetic recording of tests/support/logs.py, written once for the session."""
    return write_synthetic(tmp_path_factory.mktemp("logs") / "synthetic.mcap")
