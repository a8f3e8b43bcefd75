"""MAVProxy, typed at its prompt, against the real `sitl` and `autopilot`: a global mission
loaded and flown, the parameters fetched at connect."""

import math
import re
import subprocess
import threading
import time

from pymavlink import mavutil

from auvlink.geo import GeoOrigin
from tests.support.text import number
from tools.stack import BIN

M = mavutil.mavlink


def _global_wpl(path, local_points):
    """A QGC WPL 110 file for an ArduPilot vehicle, as Mission Planner writes one: home in
    row 0 (the origin, in MAV_FRAME_GLOBAL), the points in MAV_FRAME_GLOBAL_RELATIVE_ALT about
    the default origin from row 1."""
    origin = GeoOrigin()
    lines = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{origin.lat:.8f}\t{origin.lon:.8f}\t0\t1"]
    for i, (x, y, z) in enumerate(local_points, start=1):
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

    def wait_for(self, pattern: str, timeout: float) -> str | None:
        """The first line MAVProxy prints that matches ``pattern`` (a regular expression)
        within ``timeout`` s, or None."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = next((line for line in list(self.lines) if re.search(pattern, line)), None)
            if found is not None:
                return found
            time.sleep(0.1)
        return None

    def close(self):
        self.type("exit")
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def _parameter_count(stack) -> int:
    """How many parameters the vehicle says it has (PARAM_VALUE's param_count), asked over
    MAVLink; the ground-station port is then left for MAVProxy."""
    stack.wait_heartbeat()
    m = stack.gcs()
    try:
        for _ in range(10):
            m.mav.param_request_read_send(stack.sysid, 1, b"", 0)
            value = m.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
            if value is not None:
                return value.param_count
    finally:
        stack.close_gcs()
    raise AssertionError("no PARAM_VALUE for PARAM_REQUEST_READ of index 0")


def test_mavproxy_loads_a_global_mission_and_flies_it(stack, tmp_path):
    mission = tmp_path / "survey.txt"
    _global_wpl(mission, [(5.0, 0.0, 2.0), (5.0, 5.0, 3.0)])
    mp = Typist(stack, tmp_path)
    try:
        assert mp.wait_for("Detected vehicle", 30)
        mp.type(f"wp load {mission}")
        assert mp.wait_for("MISSION_ACK: TYPE_MISSION: ACCEPTED", 30)
        mp.type("mode AUTO")
        assert mp.wait_for("Mode AUTO", 30)
        for _ in range(10):  # refused until the vehicle has its first fix, as ArduSub does
            mp.type("arm throttle")
            if mp.wait_for("AP: Armed", 3):
                break
        assert mp.wait_for("mission complete", 120)
    finally:
        mp.close()
    p = stack.recv("LOCAL_POSITION_NED")
    assert math.dist((p.x, p.y, p.z), (5.0, 5.0, 3.0)) < 0.5


def test_mavproxy_gets_the_parameters_over_ftp(stack, tmp_path):
    """MAVProxy asks for ``@PARAM/param.pck?withdefaults=1`` over MAVLink FTP first; the
    vehicle serves it, so every parameter arrives in that one file ("(ftp)"), with no FTP
    timeout and no fallback to PARAM_REQUEST_LIST on the way."""
    count = _parameter_count(stack)
    mp = Typist(stack, tmp_path)
    try:
        assert mp.wait_for("Detected vehicle", 30)
        received = mp.wait_for(r"Received \d+ parameters", 60)
        assert received is not None and "(ftp)" in received
        assert number(received, "Received") == count
        assert not any("FTP: request timed out" in line for line in mp.lines)
        assert not any("fence breach" in line for line in mp.lines)  # there is no fence
    finally:
        mp.close()


def test_mavproxy_flies_depth_hold_with_an_rc_override(stack, tmp_path):
    """`mode ALT_HOLD`, `arm throttle`, `rc 5 1700` as a MAVProxy user types them: channel 5
    is ArduSub's forward channel, and depth hold keeps the depth while it drives."""
    mp = Typist(stack, tmp_path)
    try:
        assert mp.wait_for("Detected vehicle", 30)
        mp.type("mode ALT_HOLD")
        assert mp.wait_for("Mode ALT_HOLD", 30)
        for _ in range(10):  # refused until the vehicle has its first fix, as ArduSub does
            mp.type("arm throttle")
            if mp.wait_for("AP: Armed", 3):
                break
        mp.type("rc 5 1700")  # MAVProxy repeats the override every second while it holds
        assert mp.wait_for("Mode ALT_HOLD", 1)
        time.sleep(3.0)  # lockstep: minutes of the vehicle's time pass meanwhile
        mp.type("rc 5 1500")
        time.sleep(0.5)
    finally:
        mp.close()
    p = stack.recv("LOCAL_POSITION_NED")
    assert p.x > 10.0 and abs(p.y) < 1.0  # forward is north at heading 0
    assert abs(p.z) < 0.1  # the depth it was entered at (the surface) held
