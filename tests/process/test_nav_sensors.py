"""`sitl --nav sensors --lockstep` on the wire: a stand-in autopilot answers every HIL_SENSOR as
the real one would, reads every datagram with pymavlink's ArduPilot dialect, and finds each
sensor's message at its rate with the fields the simulator link's contract gives them; `sitl
--nav ideal` still sends ODOMETRY. Rates are counted in simulation time (the stamps)."""

from __future__ import annotations

import collections
import math
import socket
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as apm

from auvlink.geo import GeoOrigin

SAMPLE_RATE = 100
SECONDS = 20.0
"""Simulation time counted, from the first whole second the stand-in autopilot saw."""
DROPOUT = (12.0, 16.0)
"""A navigation dropout (s of simulation time): the aiding sensors are silent, the IMU not."""
ORIGIN = GeoOrigin(-33.86, 151.21)
SAMPLE_TYPES = ("HIL_SENSOR", "ODOMETRY", "SYSTEM_TIME")


def _fly_lockstep(stack, seconds: float) -> tuple[list, float]:
    """Every message the simulator sends while a stand-in autopilot answers each sample with
    zero thrust, and the first whole second of simulation time it saw: until ``seconds`` of
    simulation time after that one (or 90 s of wall time). The simulator free-runs until the
    stand-in speaks, so the samples before that are nobody's."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    sender = apm.MAVLink(None, srcSystem=stack.sysid, srcComponent=1)
    parser = apm.MAVLink(None)
    parser.robust_parsing = True
    peer = ("127.0.0.1", stack.sim_port)

    def answer(stamp: int) -> None:
        msg = apm.MAVLink_hil_actuator_controls_message(stamp, [0.0] * 16, 0, 0)
        sock.sendto(msg.pack(sender), peer)

    got: list = []
    start = end = math.inf
    newest = -math.inf
    deadline = time.monotonic() + 90.0
    try:
        while newest < end and time.monotonic() < deadline:
            try:
                data = sock.recv(65535)
            except TimeoutError:
                answer(0)  # who we are, until the simulator speaks to us
                continue
            for msg in parser.parse_buffer(data) or []:
                got.append(msg)
                if msg.get_type() in SAMPLE_TYPES:
                    if start == math.inf:
                        start = math.ceil(msg.time_usec * 1e-6)
                        end = start + seconds
                    newest = max(newest, msg.time_usec * 1e-6)
                    answer(msg.time_usec)
    finally:
        sock.close()
    assert newest >= end, f"simulation time {newest} s after 90 s of wall time, not {end}"
    return got, start


@pytest.fixture
def sensor_run(stack, tmp_path):
    """The messages of 20 s at rest 30 m above the bottom, with a dropout from 12 to 16 s."""
    scenario = tmp_path / "bottom.toml"
    scenario.write_text(
        'time_base = "simulation"\nseafloor_depth = 30.0\n'
        f'[[event]]\nat = {DROPOUT[0]}\ntype = "nav-dropout"\n'
        f"duration = {DROPOUT[1] - DROPOUT[0]}\n"
    )
    sim = stack.sitl("--lockstep", "--nav", "sensors", "--scenario", str(scenario),
                     "--origin", f"{ORIGIN.lat},{ORIGIN.lon}", "--seed", "4")  # fmt: skip
    got, start = _fly_lockstep(stack, SECONDS)
    assert sim.stop() == 0
    assert start < DROPOUT[0] - 2.0  # the window holds the dropout
    return [m for m in got if start - 1e-6 <= _stamp(m) < start + SECONDS - 1e-6], sim.output()


def _in_dropout(t: float) -> bool:
    return DROPOUT[0] - 1e-6 <= t < DROPOUT[1] - 1e-6


def _stamp(m) -> float:
    """s of simulation time of a message: its time_usec, or its time_boot_ms (NaN: none)."""
    if hasattr(m, "time_usec"):
        return m.time_usec * 1e-6
    return m.time_boot_ms * 1e-3 if hasattr(m, "time_boot_ms") else math.nan


def _first(got, kind: str) -> list:
    """(stamp, message) of each message of a type, once (a resent sample is the same again)."""
    seen, out = set(), []
    for m in got:
        key = (_stamp(m), getattr(m, "gps_id", None))
        if m.get_type() == kind and key not in seen:
            seen.add(key)
            out.append((key[0], m))
    return out


def test_each_sensor_at_its_rate_with_the_contracts_fields(sensor_run):
    got, said = sensor_run
    assert not [m for m in got if m.get_type() == "ODOMETRY"]
    imu = _first(got, "HIL_SENSOR")
    assert len(imu) == SECONDS * SAMPLE_RATE
    assert all(m.fields_updated & 0b111111 == 0b111111 for _, m in imu)
    fresh = [m for _, m in imu if m.fields_updated & 0b111000000 == 0b111000000]
    assert len(fresh) == SECONDS * 50  # the compass at 50 Hz
    assert all(m.xmag == 0.0 for _, m in imu if not m.fields_updated & 0b111000000)
    down = [m.zacc for _, m in imu]
    assert sum(down) / len(down) == pytest.approx(-9.80665 + 0.01, abs=0.01)  # at rest: -g up
    heading = [math.atan2(-(m.ymag + 0.015), m.xmag - 0.025) for m in fresh]
    assert sum(heading) / len(heading) == pytest.approx(0.0, abs=0.003)

    live = SECONDS - (DROPOUT[1] - DROPOUT[0])
    depth = _first(got, "SCALED_PRESSURE2")
    assert len(depth) == round(20 * live)
    assert not [t for t, _ in depth if _in_dropout(t)]
    assert all(1013.25 <= m.press_abs < 1013.25 + 98.0 * 0.2 and m.temperature == 1500
               for _, m in depth)  # fmt: skip

    dvl = _first(got, "VISION_POSITION_DELTA")
    assert len(dvl) == round(5 * live)
    for _, m in dvl:
        assert list(m.angle_delta) == [0.0, 0.0, 0.0]
        assert all(abs(d) < 5 * 0.02 * 0.2 for d in m.position_delta)  # at rest: noise * dt
        assert m.confidence == pytest.approx(95.0)
    assert {m.time_delta_usec for _, m in dvl[1:]} >= {200000}
    altitude = _first(got, "DISTANCE_SENSOR")
    assert [round(t, 3) for t, _ in altitude] == [round(t, 3) for t, _ in dvl]
    assert {(m.orientation, m.id, m.current_distance, m.min_distance, m.max_distance)
            for _, m in altitude} == {(25, 0, 3000, 5, 5000)}  # fmt: skip

    fixes = _first(got, "GPS_INPUT")
    gps = [m for _, m in fixes if m.gps_id == 0]
    usbl = [m for _, m in fixes if m.gps_id == 1]
    assert len(gps) == round(5 * live)
    ignored = (apm.GPS_INPUT_IGNORE_FLAG_VEL_HORIZ | apm.GPS_INPUT_IGNORE_FLAG_VEL_VERT
               | apm.GPS_INPUT_IGNORE_FLAG_SPEED_ACCURACY
               | apm.GPS_INPUT_IGNORE_FLAG_VERTICAL_ACCURACY)  # fmt: skip
    for m in gps + usbl:
        assert m.fix_type == 3 and m.ignore_flags == ignored
        x, y, _ = ORIGIN.to_local(m.lat * 1e-7, m.lon * 1e-7)
        assert math.hypot(x, y) < 5 * 2.0 * math.sqrt(2)
    assert {(m.horiz_accuracy, m.satellites_visible) for m in gps} == {(2.0, 10)}
    assert len(usbl) == round(1 * live)
    assert all(m.time_usec % 1000000 == 0 and abs(m.alt) < 3.0 for m in usbl)
    assert {round(m.horiz_accuracy, 3) for m in usbl} == {0.5}  # at the transceiver
    assert "aiding" in said and "dropped 400" in said


def test_aiding_comes_before_its_samples_hil_sensor_and_the_usbl_fix_late(sensor_run):
    got, _ = sensor_run
    next_sample = {}
    pending = []
    for m in got:
        if m.get_type() == "HIL_SENSOR":
            for other in pending:
                next_sample.setdefault(id(other), m.time_usec)
            pending = []
        elif m.get_type() in ("SCALED_PRESSURE2", "VISION_POSITION_DELTA", "GPS_INPUT"):
            pending.append(m)
    for _, m in _first(got, "SCALED_PRESSURE2") + _first(got, "VISION_POSITION_DELTA"):
        stamp = m.time_usec if hasattr(m, "time_usec") else m.time_boot_ms * 1000
        assert next_sample[id(m)] == stamp  # sent just before the sample it belongs to
    for _, m in _first(got, "GPS_INPUT"):
        late = next_sample[id(m)] - m.time_usec
        if m.gps_id == 0:
            assert late == 0
        else:  # the transceiver is at the vehicle: 0.1 s of processing, no travel time
            assert 100000 <= late < 100000 + 1e6 / SAMPLE_RATE


def test_the_ideal_mode_still_sends_odometry(stack):
    sim = stack.sitl("--lockstep", "--nav", "ideal")
    got, _ = _fly_lockstep(stack, 3.0)
    assert sim.stop() == 0
    kinds = collections.Counter(m.get_type() for m in got)
    assert kinds["ODOMETRY"] >= 300
    assert not {"HIL_SENSOR", "GPS_INPUT", "VISION_POSITION_DELTA", "SCALED_PRESSURE2"} & set(kinds)
    odometry = next(m for m in got if m.get_type() == "ODOMETRY")
    assert (odometry.x, odometry.y, odometry.z, odometry.q[0]) == (0.0, 0.0, 0.0, 1.0)
