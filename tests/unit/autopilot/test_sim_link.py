"""The simulator link with the navigation sensors: real MAVLink bytes in real UDP datagrams,
from a simulator's socket to the link's endpoint and its answers back. HIL_SENSOR is the
sample (answered with its stamp, the rules of repeated, late and restarted stamps as
ODOMETRY's); the aiding messages before it reach the estimator; bad data is refused and
counted, never fused. Simulation time throughout (the wall clock passed in is a counter)."""

from __future__ import annotations

import math
import socket

import pytest
from pymavlink.dialects.v20 import ardupilotmega as apm

from autopilot.core.depth_sensor import DepthSensor
from autopilot.core.navigation.source import NavSource
from autopilot.sim_link import SimulatorLink
from auvlink.geo import GeoOrigin
from auvlink.instances import claimed, sim_port
from auvlink.mavlink import nav_sensors as codec
from auvlink.mavlink.endpoint import LinkAddress, MavEndpoint
from auvlink.mavlink.simlink import LOCKSTEP_FLAG, SIM_CLOCK_FLAG, SIM_COMPONENT
from auvlink.nav_readings import DepthReading, DvlReading, GpsFix, ImuFrame, UsblFix
from tests.unit.autopilot.core.navigation.sensor_stream import Stream

pytestmark = pytest.mark.timeout(60)

SYSID = 1
ORIGIN = GeoOrigin(36.7, -122.1)
DVL_INTERVAL = 0.2


class Simulator:
    """The simulator's end: a UDP socket on the instance's port, packing as SIM_COMPONENT."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(5.0)
        self.mav = apm.MAVLink(None, srcSystem=SYSID, srcComponent=SIM_COMPONENT)
        self.depth = DepthSensor()
        self.link: SimulatorLink | None = None
        self.wall = 0.0

    def messages(self, readings, frame: ImuFrame) -> list:
        """One sample's messages as the simulator sends them: the aiding readings first."""
        msgs = []
        for r in readings:
            if isinstance(r, DepthReading):
                msgs.append(codec.encode_pressure(r.t, self.depth.pressure_hpa(r.z), 12.0))
            elif isinstance(r, DvlReading):
                msgs.append(codec.encode_dvl(r, DVL_INTERVAL, 0.02))
                msgs.append(codec.encode_altitude(r.t, 12.0, 0.1, 80.0))
            elif isinstance(r, UsblFix):
                msgs.append(codec.encode_usbl(r, ORIGIN, 1.0))
            elif isinstance(r, GpsFix):
                msgs.append(codec.encode_gps(r, ORIGIN, 2.0))
        return [*msgs, codec.encode_imu(frame)]

    def send(self, msgs: list) -> list[bool]:
        """Each message in a datagram of its own, to the link; what ``take`` said of each."""
        link = self.link
        assert link is not None
        for msg in msgs:
            self.sock.sendto(msg.pack(self.mav), link.endpoint.sock.getsockname())
        said: list[bool] = []
        while len(said) < len(msgs):
            got = link.endpoint.wait_recv(timeout=5.0)
            assert got, "the datagrams did not arrive"
            for msg in got:
                self.wall += 0.01
                said.append(link.take(msg, self.wall))
        return said

    def answer(self) -> apm.MAVLink_hil_actuator_controls_message:
        data, _ = self.sock.recvfrom(4096)
        msg = apm.MAVLink(None).decode(bytearray(data))
        assert msg.get_type() == "HIL_ACTUATOR_CONTROLS"
        return msg

    def close(self) -> None:
        self.sock.close()


@pytest.fixture
def sim():
    with claimed() as instance:
        simulator = Simulator(sim_port(instance))
        endpoint = MavEndpoint(LinkAddress("udpout", "127.0.0.1", sim_port(instance)), SYSID, 1)
        fixes: list[float] = []
        simulator.link = SimulatorLink(
            endpoint, SYSID, on_fix=fixes.append, on_lockstep=lambda _: None,
            nav=NavSource(), origin=ORIGIN, depth_of=simulator.depth.depth_m,
        )  # fmt: skip
        simulator.fixes = fixes
        yield simulator
        endpoint.close()
        simulator.close()


def fly(sim: Simulator, stream: Stream, seconds: float) -> None:
    """Samples over the link, each answered as the autopilot does after its tick."""
    for _ in range(round(seconds / 0.01)):
        said = sim.send(sim.messages(*stream.step()))
        assert said[-1] and not any(said[:-1])  # the HIL_SENSOR alone is a sample
        sim.link.answer([0.0] * 8, armed=False)
        assert sim.answer().time_usec == sim.link.stamp


def test_the_sensors_through_the_wire_give_the_estimate_the_vehicle_flies_on(sim):
    stream = Stream(seed=21)
    fly(sim, stream, 30.0)
    link = sim.link
    fix = link.fix
    assert fix is not None and fix.t == pytest.approx(stream.t)
    assert math.hypot(fix.x - stream.x, fix.y - stream.y) < 1.0
    assert fix.z == pytest.approx(stream.z, abs=0.05)
    assert abs(math.remainder(fix.psi - stream.psi, math.tau)) < 0.03
    stats = link.nav.navigator.stats
    assert stats["usbl"].fused >= 25 and stats["dvl"].fused >= 140
    assert stats["depth"].fused >= 580 and stats["compass"].fused >= 1400
    assert all(s.refused == 0 and s.gated == 0 for s in stats.values())
    assert link.counters.sensor_samples == 3000 and link.counters.foreign == 0
    assert link.fix_t == pytest.approx(stream.t) and sim.fixes  # depth at 20 Hz renews it
    assert link.altitude == pytest.approx((stream.t - 0.17, 12.0), abs=0.001)  # the last ping


def test_a_sample_again_is_answered_again_and_a_late_or_duplicated_one_dropped(sim):
    stream = Stream(seed=22)
    fly(sim, stream, 1.0)
    link = sim.link
    readings, frame = stream.step()
    imu = codec.encode_imu(frame)
    assert sim.send([imu]) == [True]
    assert sim.send([imu]) == [False]  # duplicated before the answer: the IMU taken once
    assert link.counters.late == 1
    link.answer([0.1] * 8, armed=True)
    first = sim.answer()
    assert sim.send([imu]) == [False]  # our answer was lost: the same answer again
    again = sim.answer()
    assert (again.time_usec, again.controls) == (first.time_usec, first.controls)
    assert link.counters.resent == 1
    old = codec.encode_imu(ImuFrame(frame.t - 0.5, frame.accel, frame.gyro, None))
    assert sim.send([old]) == [False] and link.counters.late == 2
    assert link.nav.navigator.stats["imu"].refused == 0  # the link dropped them, not the filter
    assert link.nav.navigator.t == pytest.approx(frame.t)


def test_a_restarted_simulator_restarts_the_estimator_at_its_first_fix(sim):
    stream = Stream(seed=23)
    fly(sim, stream, 3.0)  # more than SIM_RESTART_S: a clock back at 0.01 s is a restart
    assert sim.link.nav.started
    again = Stream(seed=24)
    sim.send(sim.messages(*again.step()))
    assert sim.link.sim_t == pytest.approx(0.01)
    assert not sim.link.nav.started and sim.link.fix is None
    fly(sim, again, 1.0)  # the first acoustic fix at 0.5 s starts it again
    assert sim.link.nav.started and sim.link.fix.t == pytest.approx(again.t)


def test_bad_sensor_data_on_the_wire_is_refused_counted_and_never_fused(sim):
    stream = Stream(seed=25)
    fly(sim, stream, 20.0)
    link = sim.link
    nav = link.nav.navigator
    before = {k: (s.fused, dict(s.rejected)) for k, s in nav.stats.items()}
    _, frame = stream.step()
    t = frame.t
    depth_nan = codec.encode_pressure(t, math.nan, 12.0)
    depth_future = codec.encode_pressure(t + 2.0, sim.depth.pressure_hpa(30.0), 12.0)
    depth_backwards = codec.encode_pressure(t - 3.0, sim.depth.pressure_hpa(30.0), 12.0)
    depth_jump = codec.encode_pressure(t, sim.depth.pressure_hpa(900.0), 12.0)
    dvl_no_interval = apm.MAVLink_vision_position_delta_message(
        round(t * 1e6), 0, (0.0, 0.0, 0.0), (0.04, 0.02, 0.0), 90
    )
    dvl_no_lock = codec.encode_dvl(DvlReading(t, 0.2, 0.1, 0.0), DVL_INTERVAL, 0.4)  # 0 %
    dvl_absurd = codec.encode_dvl(DvlReading(t, 40.0, 0.0, 0.0), DVL_INTERVAL, 0.02)
    gps_bad_lat = codec.encode_gps(GpsFix(t, 0.0, 0.0), ORIGIN, 2.0)
    gps_bad_lat.lat = 1_000_000_000  # 100 degrees
    usbl_outlier = codec.encode_usbl(UsblFix(t, stream.x + 80.0, stream.y, 30.0, 60.0), ORIGIN, 1.0)
    imu_nan = codec.encode_imu(ImuFrame(t, (math.nan, 0.0, -9.8), (0.0, 0.0, 0.0), None))
    bad = [depth_nan, depth_future, depth_backwards, depth_jump, dvl_no_interval, dvl_no_lock,
           dvl_absurd, gps_bad_lat, usbl_outlier, imu_nan]  # fmt: skip
    said = sim.send(bad)
    assert said == [False] * 9 + [True]  # the NaN IMU is still the sample: time moves on
    assert link.fix.t == pytest.approx(t - 0.01)  # the filter did not: nothing of it used
    assert nav.stats["depth"].refused == sum(before["depth"][1].values())  # held, not judged
    fly(sim, stream, 0.01)  # the next sample: the held readings judged
    after = {k: (s.fused, s.rejected) for k, s in nav.stats.items()}
    added = {
        (k, reason): n - before[k][1][reason]
        for k, (_, rejected) in after.items()
        for reason, n in rejected.items()
        if n != before[k][1][reason]
    }
    assert added == {
        ("depth", "nonfinite"): 1, ("depth", "future"): 1, ("depth", "backwards"): 1,
        ("depth", "jump"): 1, ("dvl", "nonfinite"): 1, ("dvl", "invalid"): 1,
        ("dvl", "jump"): 1, ("gps", "nonfinite"): 1, ("imu", "nonfinite"): 1,
    }  # fmt: skip
    assert nav.stats["usbl"].gated == 1  # an 80 m outlier: judged by its innovation, gated
    assert all(after[k][0] == before[k][0] for k in ("dvl", "gps", "usbl"))
    assert link.fix.t == pytest.approx(t + 0.01)
    verdicts = [(v.sensor, v.verdict) for v in link.nav.verdicts if v.verdict != "fused"]
    assert ("usbl", "gated") in verdicts and ("imu", "nonfinite") in verdicts
    line = link.nav.counts_line()
    depth = nav.stats["depth"]
    assert f"depth {depth.fused}/0/4" in line
    assert "refused nonfinite 4, backwards 1, future 1, jump 2, invalid 1" in line


def test_without_aiding_readings_the_fix_ages_on_the_simulation_clock(sim):
    """A navigation dropout in sensor mode: HIL_SENSOR keeps coming, the aiding messages stop;
    the fix's age (the navigation failsafe's clock) grows in simulation time."""
    sim.send([apm.MAVLink_heartbeat_message(
        apm.MAV_TYPE_SUBMARINE, apm.MAV_AUTOPILOT_INVALID, apm.MAV_MODE_FLAG_HIL_ENABLED,
        LOCKSTEP_FLAG | SIM_CLOCK_FLAG, apm.MAV_STATE_ACTIVE, 3,
    )])  # fmt: skip
    stream = Stream(seed=26)
    fly(sim, stream, 5.0)
    link = sim.link
    assert link.sim_clock and link.fix_age(sim.wall) < 0.06
    renewed = len(sim.fixes)
    for _ in range(150):
        _, frame = stream.step()
        sim.send([codec.encode_imu(frame)])
        link.answer([0.0] * 8, armed=False)
        sim.answer()
    assert link.fix.t == pytest.approx(stream.t)  # the filter dead-reckons on
    assert link.fix_age(sim.wall) == pytest.approx(1.5, abs=0.06)
    assert len(sim.fixes) == renewed
    fly(sim, stream, 0.05)  # depth again
    assert link.fix_age(sim.wall) < 0.06 and len(sim.fixes) > renewed
