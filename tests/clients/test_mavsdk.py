"""MAVSDK (MissionRaw and Action, as a user's script: tests/clients/mavsdk_mission.py) against
the real `sitl` and `autopilot`."""

import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parent / "mavsdk_mission.py"


def test_mavsdk_uploads_arms_starts_and_finishes_a_mission(stack):
    """Its own process: MAVSDK is a native library, its teardown belongs to a process of its
    own. MAVSDK is a dev dependency: a missing one fails here, it does not skip."""
    run = subprocess.run(
        [sys.executable, str(SCRIPT), str(stack.gcs_port)],
        capture_output=True,
        text=True,
        timeout=240,
        stdin=subprocess.DEVNULL,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    progress = re.findall(r"^progress (\d+)/(\d+)$", run.stdout, re.MULTILINE)
    assert progress == [("2", "2")]
