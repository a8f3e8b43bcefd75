"""Real ground-station clients against real `sitl` and `autopilot` processes: MAVProxy typed at
its prompt, MAVSDK's MissionRaw and Action, pymavlink's own mission tools."""

import math
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from pymavlink import mavutil, mavwp

from autopilot.mavlink.onboard import Onboard
from auvlink.geo import GeoOrigin
from auvlink.vehicle import load_vehicle
from tools.stack import BIN, Stack

M = mavutil.mavlink


@pytest.fixture
def stack(tmp_path):
    s = Stack(tmp_path)
    s.sitl("--lockstep")
    s.autopilot()
    yield s
    s.close()


def _global_wpl(path, local_points):
    """A QGC WPL 110 file in MAV_FRAME_GLOBAL_RELATIVE_ALT about the default origin."""
    origin = GeoOrigin()
    lines = ["QGC WPL 110"]
    for i, (x, y, z) in enumerate(local_points):
        g = origin.to_geodetic(x, y, z)
        fields = [
            i,
            0,
            M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
            M.MAV_CMD_NAV_WAYPOINT,
            0,
            0.5,
            0,
            "nan",
            f"{g.lat:.8f}",
            f"{g.lon:.8f}",
            f"{g.alt:.3f}",
            1,
        ]
        lines.append("\t".join(str(f) for f in fields))
    path.write_text("\n".join(lines) + "\n")


class Typist:
    """MAVProxy's interactive prompt, with commands typed into its stdin one at a time."""

    def __init__(self, stack, cwd):
        self.proc = subprocess.Popen(
            [
                str(BIN / "mavproxy.py"),
                f"--master=udpin:127.0.0.1:{stack.gcs_port}",
                "--no-state",
                "--target-system",
                str(stack.sysid),
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            cwd=cwd,
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line)

    def type(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def wait_for(self, text: str, timeout: float) -> bool:
        deadline = time.time() + timeout
        while time.time() < deadline:
            if any(text in line for line in self.lines):
                return True
            time.sleep(0.1)
        return False

    def close(self):
        self.type("exit")
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def test_mavproxy_loads_a_global_mission_and_flies_it(stack, tmp_path):
    mission = tmp_path / "survey.txt"
    _global_wpl(mission, [(5.0, 0.0, 2.0), (5.0, 5.0, 3.0)])
    mp = Typist(stack, tmp_path)
    try:
        assert mp.wait_for("Detected vehicle", 20)
        mp.type(f"wp load {mission}")
        assert mp.wait_for("MISSION_ACK: TYPE_MISSION: ACCEPTED", 15)
        mp.type("mode AUTO")
        assert mp.wait_for("Mode AUTO", 10)
        for _ in range(10):  # refused until the vehicle has its first fix, as ArduSub does
            mp.type("arm throttle")
            if mp.wait_for("AP: Armed", 3):
                break
        assert mp.wait_for("mission complete", 60)
    finally:
        mp.close()
    p = stack.recv("LOCAL_POSITION_NED")
    assert math.dist((p.x, p.y, p.z), (5.0, 5.0, 3.0)) < 0.5


def test_mavsdk_uploads_arms_and_starts_a_mission(stack):
    pytest.importorskip("mavsdk")
    script = Path(__file__).parent / "mavsdk_mission.py"
    run = subprocess.run(
        [sys.executable, str(script), str(stack.gcs_port)],
        capture_output=True,
        text=True,
        timeout=150,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "progress 2/2" in run.stdout


def test_pymavlink_mission_tools_round_trip(stack, tmp_path):
    stack.wait_heartbeat()
    m = stack.gcs()
    loader = mavwp.MAVWPLoader(target_system=stack.sysid, target_component=1)
    for seq, (x, y, z) in enumerate([(3.0, 0.0, 1.0), (3.0, -3.0, 2.0)]):
        loader.add(
            M.MAVLink_mission_item_int_message(
                stack.sysid,
                1,
                seq,
                M.MAV_FRAME_LOCAL_NED,
                M.MAV_CMD_NAV_WAYPOINT,
                0,
                1,
                0,
                0.5,
                0,
                float("nan"),
                int(x * 1e4),
                int(y * 1e4),
                z,
            )
        )
    written = tmp_path / "local.txt"
    loader.save(str(written))
    reread = mavwp.MAVWPLoader()
    assert reread.load(str(written)) == 2
    m.mav.mission_count_send(stack.sysid, 1, reread.count(), 0)
    while True:
        msg = m.recv_match(
            type=["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], blocking=True, timeout=5
        )
        assert msg is not None
        if msg.get_type() == "MISSION_ACK":
            assert msg.type == M.MAV_MISSION_ACCEPTED
            break
        w = reread.wp(msg.seq)
        m.mav.mission_item_int_send(
            stack.sysid,
            1,
            w.seq,
            w.frame,
            w.command,
            0,
            1,
            w.param1,
            w.param2,
            w.param3,
            w.param4,
            int(w.x),
            int(w.y),
            w.z,
        )
    assert stack.set_mode(3).result == M.MAV_RESULT_ACCEPTED
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    reached = set()
    deadline = time.time() + 60
    while time.time() < deadline and reached != {0, 1}:
        msg = stack.recv("MISSION_ITEM_REACHED", 1.0)
        if msg is not None:
            reached.add(msg.seq)
    assert reached == {0, 1}


def test_mavproxy_gets_the_parameters_at_once(stack, tmp_path):
    """MAVProxy asks for the parameters over MAVLink FTP first: unanswered, it fell back to
    PARAM_REQUEST_LIST after ~11 s at every connect; the vehicle's NAK sends it there at once."""
    stack.sitl("--lockstep")
    stack.autopilot()
    mp = Typist(stack, tmp_path)
    try:
        assert mp.wait_for("Detected vehicle", 20)
        count = len(Onboard.build(load_vehicle("auv")).params.specs)
        assert mp.wait_for(f"Received {count} parameters", 5)  # measured 1.2 s (11.2 s before)
        assert not any("FTP: request timed out" in line for line in mp.lines)
        assert not any("fence breach" in line for line in mp.lines)  # there is no fence
    finally:
        mp.close()
