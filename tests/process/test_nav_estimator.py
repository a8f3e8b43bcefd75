"""The autopilot process with the navigation sensors: a simulator played by the test sends the
sensors' real MAVLink bytes (the codec's encoders) in lockstep to a real `autopilot --udp`,
with bad data among them. The autopilot answers every HIL_SENSOR with its stamp, publishes
the filter's estimate and each reading's verdict on the bus (recorded, read back, summarised
by `groundstation log summary`), and its exit line counts what it refused. Then the real
pair, `sitl --nav sensors --lockstep` and `autopilot`, keeps station at 30 m on its estimate.
Simulation time."""

from __future__ import annotations

import math
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as apm

from auvlink.mavlink import nav_sensors as codec
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.simlink import LOCKSTEP_FLAG, SIM_CLOCK_FLAG, SIM_COMPONENT
from auvlink.nav_readings import DvlReading, GpsFix, ImuFrame
from auvlink.processes import Stack, groundstation
from tests.support.bus import wait_for
from tests.support.missions import read_topics
from tests.support.text import number
from tests.unit.autopilot.core.navigation.sensor_stream import Stream
from tests.unit.autopilot.test_sim_link import ORIGIN, Simulator

pytestmark = pytest.mark.timeout(240)


class LockstepSimulator(Simulator):
    """The simulator's end for a process: HEARTBEAT with the lockstep flags, then each sample
    sent until its answer comes back."""

    def __init__(self, port: int, sysid: int) -> None:
        super().__init__(port)
        self.mav = apm.MAVLink(None, srcSystem=sysid, srcComponent=SIM_COMPONENT)
        self.peer: tuple[str, int] | None = None
        self.sock.settimeout(0.05)

    def wait_for_autopilot(self, tries: int = 400) -> None:
        for _ in range(tries):
            try:
                _, self.peer = self.sock.recvfrom(4096)
                return
            except TimeoutError:
                continue
        raise AssertionError("no datagram from the autopilot")

    def _send(self, msg) -> None:
        self.sock.sendto(msg.pack(self.mav), self.peer)

    def heartbeat(self) -> None:
        self._send(apm.MAVLink_heartbeat_message(
            apm.MAV_TYPE_SUBMARINE, apm.MAV_AUTOPILOT_INVALID, apm.MAV_MODE_FLAG_HIL_ENABLED,
            LOCKSTEP_FLAG | SIM_CLOCK_FLAG, apm.MAV_STATE_ACTIVE, 3,
        ))  # fmt: skip

    def step(self, msgs: list) -> None:
        """The sample's messages, its HIL_SENSOR last, again until it is answered."""
        stamp = msgs[-1].time_usec
        for msg in msgs:
            self._send(msg)
        for _ in range(200):
            try:
                data, _ = self.sock.recvfrom(4096)
            except TimeoutError:
                self._send(msgs[-1])
                continue
            answer = apm.MAVLink(None).decode(bytearray(data))
            if answer.get_type() == "HIL_ACTUATOR_CONTROLS" and answer.time_usec == stamp:
                return
        raise AssertionError(f"sample {stamp} not answered")


def test_the_autopilot_flies_on_the_filter_and_counts_the_bad_data_it_refused(stack, tmp_path):
    log = tmp_path / "nav.mcap"
    recorder = stack.recorder(log)
    autopilot = stack.autopilot()
    sim = LockstepSimulator(stack.sim_port, stack.sysid)
    try:
        sim.wait_for_autopilot()
        stack.wait_bus()
        sim.heartbeat()
        stream = Stream(seed=31)
        for k in range(1500):
            readings, frame = stream.step()
            msgs = sim.messages(readings, frame)
            if k == 1000:  # bad data in one sample: NaN pressure, DVL without lock, GPS far off
                t = frame.t
                msgs[:0] = [
                    codec.encode_pressure(t, math.nan, 12.0),
                    codec.encode_dvl(DvlReading(t, 0.2, 0.1, 0.0), 0.2, 0.4),
                    codec.encode_gps(GpsFix(t + 5.0, 0.0, 0.0), ORIGIN, 2.0),
                ]
            if k == 1100:  # a NaN IMU frame: the sample, used for nothing
                msgs[-1] = codec.encode_imu(ImuFrame(frame.t, (math.nan, 0.0, -9.8),
                                                     frame.gyro, frame.mag))  # fmt: skip
            if k % 100 == 0:
                sim.heartbeat()
            sim.step(msgs)
        assert wait_for(lambda: log.exists() and log.stat().st_size > 0, timeout=10.0)
    finally:
        sim.close()
    assert autopilot.stop() == 0
    assert recorder.stop() == 0
    out = autopilot.output()
    assert number(out, "navigation samples") == 1500
    assert "refused nonfinite 2, future 1, invalid 1" in out  # by reason: the depth, the IMU
    assert number(out, "resent") >= 0 and number(out, "foreign") == 0
    topics = read_topics(log)
    estimates = [e for e in topics["nav/estimate"] if e["source"] == "filter"]
    assert len(estimates) > 1000  # every tick after the start (100 Hz, 15 s)
    last = estimates[-1]
    assert last["t"] == pytest.approx(stream.t, abs=0.02)
    assert math.hypot(last["x"] - stream.x, last["y"] - stream.y) < 1.5
    assert last["z"] == pytest.approx(stream.z, abs=0.1)
    assert 0.0 < last["var_x"] < 1.0 and last["var_psi"] > 0.0
    verdicts = topics["nav/innovations"]
    refused = {(v["sensor"], v["verdict"]) for v in verdicts if v["verdict"] != "fused"}
    assert refused == {("depth", "nonfinite"), ("dvl", "invalid"), ("gps", "future"),
                       ("imu", "nonfinite")}  # fmt: skip
    fused_usbl = [v for v in verdicts if v["sensor"] == "usbl" and v["verdict"] == "fused"]
    assert len(fused_usbl) >= 12 and all(v["stamp"] < v["t"] for v in fused_usbl)  # delayed
    summary = groundstation("log", "summary", str(log), capture_output=True, timeout=60)
    assert summary.returncode == 0, summary.stderr
    assert "nav/innovations" in summary.stdout


# --- with the simulator's sensors (`sitl --nav sensors`) -----------------------------------

HOLD = (5.0, -3.0, 30.0)
"""The held pose (m, NED): the vehicle starts at the origin at the surface."""
HOLD_FROM_S, HOLD_TO_S = 90.0, 210.0
"""The window judged, s of simulation time from the target's sending: 120 s of holding, from
25 s after the vehicle is at depth (within 0.02 m by 70 s; from 80 s the horizontal error per
10 s is 0.09-0.20 m, as it still is at 270 s)."""
HORIZONTAL_BOUND_M, DEPTH_BOUND_M = 0.5, 0.1


def test_station_keeping_at_30_m_on_the_sensors_stays_within_its_bound(tmp_path):
    """GUIDED to 30 m, then held on the estimate: the truth stays within 0.5 m horizontally and
    0.1 m in depth of the target for 120 s of simulation time, from 90 s to 210 s (measured:
    0.20 m and 0.02 m, as over 150-270 s). The compass's hard-iron bias is left uncorrected
    (COMPASS_OFS 0), the DVL at 50 m above the 80 m seafloor is at the edge of its range, so the
    USBL's fixes (about 0.8 m SD each at this range, 1 Hz) bound the drift; the pressure sensor
    holds the depth."""
    stack = Stack(tmp_path, nav="sensors")
    try:
        log = tmp_path / "hold.mcap"
        recorder = stack.recorder(log)
        stack.wait_bus()
        stack.sitl("--lockstep")
        autopilot = stack.autopilot()
        stack.wait_heartbeat()
        assert stack.set_mode(Mode.GUIDED).result == 0
        assert stack.arm(timeout=60.0).result == 0
        gcs = stack.gcs()
        for _ in range(3):
            gcs.mav.set_position_target_local_ned_send(
                0, stack.sysid, 1, apm.MAV_FRAME_LOCAL_NED, 0b110111111000, *HOLD,
                0, 0, 0, 0, 0, 0, 0, 0,
            )  # fmt: skip
            time.sleep(0.05)
        start = stack.sim_time()
        deadline = time.monotonic() + 180.0
        while stack.sim_time() < start + HOLD_TO_S + 5.0:
            stack.send_gcs_heartbeat()
            assert time.monotonic() < deadline, "the flight took too long"
        assert autopilot.stop() == 0
        assert recorder.stop() == 0
        out = autopilot.output()
    finally:
        stack.close()
    topics = read_topics(log)
    truth = [r for r in topics["sim/truth"] if start + HOLD_FROM_S <= r["t"] <= start + HOLD_TO_S]
    assert len(truth) > 10_000
    horizontal = max(math.hypot(r["x"] - HOLD[0], r["y"] - HOLD[1]) for r in truth)
    depth = max(abs(r["z"] - HOLD[2]) for r in truth)
    assert horizontal < HORIZONTAL_BOUND_M, (horizontal, out[-1500:])
    assert depth < DEPTH_BOUND_M, (depth, out[-1500:])
    filtered = [e for e in topics["nav/estimate"] if e["source"] == "filter"]
    assert filtered and number(out, "navigation samples") > 100 * HOLD_TO_S
