"""tools/nav_results.py as a user runs it: a real process on short missions, its table read
back, the docs page and its figures written and linked."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tools.nav_results import AXES, CONTROLLERS, MISSIONS, PAGE, SETTLE_S

pytestmark = pytest.mark.timeout(180)

DURATION = 36.0
"""6 s past the settling time: 600 samples counted per run at 100 Hz."""
PNG = b"\x89PNG\r\n\x1a\n"


def run_tool(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "tools.nav_results", *args],
        capture_output=True, text=True, timeout=170,
    )  # fmt: skip


def test_short_missions_give_the_table_the_page_and_the_figures(tmp_path):
    result = run_tool(
        "--spiral-duration", str(DURATION), "--survey-duration", str(DURATION),
        "--docs", str(tmp_path),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    rows = [
        ln.split("|")[1:-1]
        for ln in result.stdout.splitlines()
        if re.match(r"\| (spiral|survey) ", ln)
    ]
    assert len(rows) == len(MISSIONS) * len(CONTROLLERS) * len(AXES)
    samples = round((DURATION - SETTLE_S) * 100)
    for mission, kind, axis, *numbers, n in (map(str.strip, r) for r in rows):
        assert mission in MISSIONS and kind in CONTROLLERS and axis in AXES
        control_rms, control_max, nav_rms, nav_max = map(float, numbers)
        assert 0.0 < control_rms <= control_max
        assert 0.0 < nav_rms <= nav_max
        assert int(n) == samples
    horizontal = [float(r[5]) for r in rows if r[2].strip() in ("x", "y")]
    assert max(horizontal) < 1000.0  # mm: the USBL's 0.87 m fix SD bounds the position
    assert "refused none" in result.stdout
    assert "navigation results" in result.stderr  # the progress bar
    page = (tmp_path / PAGE).read_text()
    links = re.findall(r"\]\((figures/[^)]+\.png)\)", page)
    assert len(links) == 2 * len(MISSIONS)
    for link in links:
        data = (tmp_path / link).read_bytes()
        assert data.startswith(PNG) and len(data) < 150_000
    assert "| survey | pid | psi |" in page


def test_a_duration_within_the_settling_time_is_refused(tmp_path):
    result = run_tool("--spiral-duration", "10", "--docs", str(tmp_path))
    assert result.returncode == 2
    assert "--spiral-duration must be above 30 s, got 10" in result.stderr
    assert not any(tmp_path.iterdir())
