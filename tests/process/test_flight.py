"""`sitl` and `autopilot` as real processes over MAVLink: start order, station keeping,
failsafes, restarts, and bad datagrams."""

import re
import signal
import socket
import statistics
import time

import pytest
from pymavlink import mavutil

from auvlink.mavlink.modes import Mode
from tests.support.gcs import param_set
from tests.support.text import number

M = mavutil.mavlink
POSHOLD, GUIDED = Mode.POSHOLD, Mode.GUIDED
CURRENT = "0.2,0,0"


def _position(stack, after_ms: int = 0):
    return stack.recv("LOCAL_POSITION_NED", 5.0, lambda m: m.time_boot_ms >= after_ms)


def _hold_in_current(stack, seconds: float) -> float:
    """Arm in POSHOLD in a 0.2 m/s current; the largest excursion from the held pose."""
    stack.wait_heartbeat()
    assert stack.set_mode(POSHOLD).result == 0
    assert stack.arm().result == 0
    start = _position(stack)
    held = (start.x, start.y, start.z)
    settle_ms = start.time_boot_ms + 2000
    worst = 0.0
    end_ms = start.time_boot_ms + int(seconds * 1000)
    while True:
        stack.send_gcs_heartbeat()
        p = _position(stack, settle_ms)
        assert p is not None, "telemetry stopped"
        worst = max(worst, max(abs(a - b) for a, b in zip((p.x, p.y, p.z), held, strict=True)))
        if p.time_boot_ms >= end_ms:
            return worst


@pytest.mark.parametrize("order", ["sim-first", "autopilot-first"])
def test_poshold_keeps_the_pose_in_a_current_whatever_the_start_order(stack, order):
    if order == "sim-first":
        stack.sitl("--lockstep", "--current", CURRENT)
        time.sleep(0.5)
        stack.autopilot()
    else:
        stack.autopilot()
        time.sleep(0.5)
        stack.sitl("--lockstep", "--current", CURRENT)
    hb = stack.wait_heartbeat()
    assert hb.type == M.MAV_TYPE_SUBMARINE
    assert _hold_in_current(stack, 30.0) < 0.05


def test_poshold_in_real_time(stack):
    stack.sitl("--current", CURRENT)
    stack.autopilot()
    assert _hold_in_current(stack, 6.0) < 0.05


def test_killing_the_simulator_trips_the_navigation_failsafe(stack):
    sim = stack.sitl()
    stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(POSHOLD)
    assert stack.arm().result == 0
    time.sleep(0.5)
    sim.stop(signal.SIGKILL)  # simulation time stops: the silence is judged on the wall
    # clock (when it trips, counted in simulation time: test_scenarios' dropout in lockstep)
    text = stack.recv("STATUSTEXT", 10.0, lambda m: "navigation fix lost" in m.text)
    assert text is not None
    critical = M.MAV_STATE_CRITICAL
    hb = stack.recv("HEARTBEAT", 3.0, lambda m: m.system_status == critical)
    assert hb is not None


def test_killing_the_autopilot_leaves_the_simulator_running(stack):
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert stack.arm().result == 0
    ap.stop(signal.SIGKILL)
    time.sleep(1.5)
    assert sim.alive()
    stack.drain()  # the killed autopilot's last HEARTBEAT (armed) is no news of the new one
    stack.autopilot()
    hb = stack.recv("HEARTBEAT", 10.0, lambda m: m.get_srcSystem() == stack.sysid)
    assert hb is not None
    assert not hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert _position(stack) is not None  # and it flies on the simulator that kept running


def test_a_faster_than_real_time_run_controls_at_the_rate_of_simulation_time(stack):
    """--speedup 10 without lockstep: the autopilot ticks on the vehicle's clock (100 Hz of
    simulation time, 1 kHz of wall time), so it flies as at 1x, only sooner. On the wall
    clock it controlled at 10 Hz of simulation time and swung +-0.5 m around the target."""
    sim = stack.sitl("--speedup", "10")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(GUIDED).result == 0
    assert stack.arm().result == 0
    gcs = stack.gcs()
    start = _position(stack)
    for _ in range(3):
        gcs.mav.set_position_target_local_ned_send(
            0, stack.sysid, 1, M.MAV_FRAME_LOCAL_NED, 0b110111111000,
            3.0, 2.0, 5.0, 0, 0, 0, 0, 0, 0, 0, 0,
        )  # fmt: skip
        time.sleep(0.05)
    settled = start.time_boot_ms + 60_000  # 60 s of simulation, ~6 s here
    assert stack.recv("LOCAL_POSITION_NED", 30.0, lambda m: m.time_boot_ms >= settled)
    worst = 0.0
    for _ in range(30):
        p = _position(stack, settled)
        assert p is not None
        worst = max(worst, abs(p.x - 3.0), abs(p.y - 2.0), abs(p.z - 5.0))
    assert worst < 0.02, (p, ap.output()[-2000:])
    assert (ap.stop(), sim.stop()) == (0, 0)
    ticks = int(re.findall(r"overruns \d+/(\d+)", ap.output())[-1])
    sim_t = number(sim.output(), "stopped at t")
    assert ticks == pytest.approx(100 * sim_t, rel=0.1)  # one tick per 10 ms of the vehicle


def test_the_default_streams_arrive_stamped_with_simulation_time(stack):
    """The documented default telemetry, without asking for it, in lockstep (simulation time
    far ahead of the wall clock's boot time): MISSION_CURRENT too when there is no mission."""
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(POSHOLD)
    assert stack.arm().result == 0
    wanted = {
        "SYS_STATUS", "ATTITUDE", "LOCAL_POSITION_NED", "POSITION_TARGET_LOCAL_NED",
        "MISSION_CURRENT", "GPS_GLOBAL_ORIGIN", "HOME_POSITION", "GLOBAL_POSITION_INT",
    }  # fmt: skip
    got = {}
    gcs = stack.gcs()
    deadline = time.time() + 10
    while time.time() < deadline and not wanted <= set(got):
        msg = gcs.recv_match(type=list(wanted), blocking=True, timeout=0.5)
        if msg is not None:
            got[msg.get_type()] = msg
    assert wanted <= set(got), wanted - set(got)
    assert got["MISSION_CURRENT"].mission_state == M.MISSION_STATE_NO_MISSION
    status, fix_bits = got["SYS_STATUS"], M.MAV_SYS_STATUS_PREARM_CHECK
    assert status.onboard_control_sensors_present & fix_bits == fix_bits
    assert status.onboard_control_sensors_health & fix_bits == fix_bits  # fixes arrive: armable
    assert not status.onboard_control_sensors_present & M.MAV_SYS_STATUS_SENSOR_GPS  # no GPS
    sim_s = stack.sim_time() + 0.001  # its time_boot_ms is whole ms; time_usec finer
    for name, stamp in (
        ("GPS_GLOBAL_ORIGIN", got["GPS_GLOBAL_ORIGIN"].time_usec / 1e6),
        ("HOME_POSITION", got["HOME_POSITION"].time_usec / 1e6),
        ("ATTITUDE", got["ATTITUDE"].time_boot_ms / 1000.0),
        ("GLOBAL_POSITION_INT", got["GLOBAL_POSITION_INT"].time_boot_ms / 1000.0),
    ):
        assert 0.0 < stamp <= sim_s, (name, stamp, sim_s)
    assert (ap.stop(), sim.stop()) == (0, 0)


def _median_interval_ms(stack, kind: str, n: int = 12) -> float:
    """The median step of ``time_boot_ms`` (simulation time) between ``n`` messages of a
    stream: its period as the vehicle keeps it, whatever the wall clock did meanwhile."""
    stamps = []
    while len(stamps) < n:
        msg = stack.recv(kind, 10.0)
        assert msg is not None, f"the {kind} stream stopped"
        stamps.append(msg.time_boot_ms)
    return statistics.median(b - a for a, b in zip(stamps, stamps[1:], strict=False))


def test_a_ground_station_sets_the_rate_of_a_stream(stack):
    """SET_MESSAGE_INTERVAL, as MAVSDK's set_rate_* and QGroundControl send it. The rate is in
    simulation time: at --speedup 4 a 2 Hz stream comes every 0.5 s of simulation time."""
    sim = stack.sitl("--speedup", "4")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    attitude = M.MAVLINK_MSG_ID_ATTITUDE
    assert _median_interval_ms(stack, "ATTITUDE") < 300  # the default: 10 Hz, 20 Hz wall cap
    assert stack.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, attitude, 500_000).result == 0
    gcs = stack.gcs()
    gcs.mav.command_long_send(
        stack.sysid, 1, M.MAV_CMD_GET_MESSAGE_INTERVAL, 0, attitude, 0, 0, 0, 0, 0, 0
    )
    reply = stack.recv("MESSAGE_INTERVAL", 3.0, lambda m: m.message_id == attitude)
    assert reply is not None and reply.interval_us == 500_000  # before its ACK, as ArduPilot
    stack.recv("ATTITUDE", 2.0)  # one at the old rate may be on its way
    assert 500 <= _median_interval_ms(stack, "ATTITUDE") <= 530  # 2 Hz, to a tick or three
    heartbeat = M.MAVLINK_MSG_ID_HEARTBEAT
    refused = stack.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, heartbeat, -1)
    assert refused.result == M.MAV_RESULT_DENIED
    assert stack.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, attitude, -1).result == 0
    stack.recv("ATTITUDE", 1.0)  # one may already be on its way
    assert stack.recv("ATTITUDE", 2.0) is None
    assert stack.recv("HEARTBEAT", 2.0) is not None
    assert (ap.stop(), sim.stop()) == (0, 0)


def test_malformed_and_foreign_datagrams_are_dropped(stack):
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(POSHOLD)
    assert stack.arm().result == 0
    junk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def other_than_ours(sysid: int) -> int:  # the stack's sysid follows its instance
        return sysid if sysid != stack.sysid else sysid + 1

    foreign = M.MAVLink(None, srcSystem=other_than_ours(77), srcComponent=1)
    bad_fix = M.MAVLink_odometry_message(
        1, 1, 12, float("nan"), 0, 0, [1, 0, 0, 0], *[0.0] * 6, [0.0] * 21, [0.0] * 21
    ).pack(foreign)
    payloads = [
        b"",
        b"\x00" * 3,
        b"\xfd" + b"\xff" * 40,
        b"garbage" * 20,
        bad_fix,
        foreign.command_long_encode(other_than_ours(99), 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(
            foreign
        ),
    ]
    autopilot_gcs_socket = next(iter(stack.gcs().clients))  # where its telemetry comes from
    for _ in range(50):
        for p in payloads:
            junk.sendto(p, ("127.0.0.1", stack.sim_port))
            junk.sendto(p, autopilot_gcs_socket)
    before = _position(stack)
    time.sleep(0.5)
    after = _position(stack, before.time_boot_ms + 1000)
    assert after is not None and abs(after.z - before.z) < 0.05  # still holding
    hb = stack.recv("HEARTBEAT", 3.0)
    assert hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED  # foreign disarm ignored
    ap_code, sim_code = ap.stop(), sim.stop()
    assert (ap_code, sim_code) == (0, 0)
    assert number(sim.output(), "bad datagrams") >= 50 * 3
    assert number(ap.output(), "gcs") >= 50 * 3
    assert number(ap.output(), "foreign") > 0


def test_commands_with_nan_or_infinite_parameters_are_refused_and_change_nothing(stack):
    """Any sender on an unsigned link can put NaN in a float: each such command gets a DENIED
    ack, and the vehicle keeps its mode, its arming and its process."""
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    stack.set_mode(POSHOLD)
    assert stack.arm().result == 0
    nan, inf = float("nan"), float("inf")
    custom = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    bad = [
        (M.MAV_CMD_DO_SET_MODE, custom, nan),
        (M.MAV_CMD_DO_SET_MODE, nan, 19),
        (M.MAV_CMD_DO_SET_MODE, custom, inf),
        (M.MAV_CMD_DO_SET_MODE, custom, 19.5),
        (M.MAV_CMD_COMPONENT_ARM_DISARM, nan),
        (M.MAV_CMD_COMPONENT_ARM_DISARM, 0.3),
        (M.MAV_CMD_DO_SET_MISSION_CURRENT, nan),
        (M.MAV_CMD_DO_SET_MISSION_CURRENT, -inf),
        (M.MAV_CMD_REQUEST_MESSAGE, nan),
        (M.MAV_CMD_REQUEST_MESSAGE, inf),
    ]
    for command, *params in bad:
        ack = stack.command(command, *params)
        assert ack.result == M.MAV_RESULT_DENIED, (command, params)
    start = stack.command(M.MAV_CMD_MISSION_START, -inf)  # no mission: refused, alive
    assert start.result == M.MAV_RESULT_DENIED
    hb = stack.recv("HEARTBEAT", 3.0)
    assert hb.custom_mode == POSHOLD and hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert ap.alive()
    assert (ap.stop(), sim.stop()) == (0, 0)
    assert number(ap.output(), "failed messages") == 0


def test_bad_parameter_values_are_refused_and_good_ones_persist(stack):
    stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    for bad in (float("nan"), float("inf"), -3.0, 1e9):
        reply = param_set(stack, "ADRC_Z_WC", bad)
        assert reply is not None and reply.param_value == pytest.approx(2.0)
    reply = param_set(stack, "ADRC_Z_W0", 1e4)  # beyond the sample rate: the loop refuses it
    assert reply.param_value == pytest.approx(10.0)
    reply = param_set(stack, "ADRC_Z_WC", 3.0)
    assert reply.param_value == pytest.approx(3.0)
    assert ap.stop() == 0
    stack.autopilot()
    stack.wait_heartbeat()
    m = stack.gcs()
    kept = None
    for _ in range(10):
        m.mav.param_request_read_send(stack.sysid, 1, b"ADRC_Z_WC", -1)
        kept = stack.recv("PARAM_VALUE", 1.0, lambda p: p.param_id == "ADRC_Z_WC")
        if kept is not None:
            break
    assert kept.param_value == pytest.approx(3.0)


def _armed(hb) -> bool:
    return bool(hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)


def _listen(stack, seconds: float) -> list:
    """HEARTBEAT and STATUSTEXT heard while the ground station says nothing for ``seconds``
    of wall time (the GCS failsafe judges silence on the wall clock: this is its stimulus)."""
    heard, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        msg = stack.gcs().recv_match(type=["HEARTBEAT", "STATUSTEXT"], blocking=True, timeout=0.2)
        if msg is not None:
            heard.append(msg)
    return heard


GCS_LOSS = [
    (0, None),  # off: nothing happens
    (1, (True, GUIDED)),  # warn: the text only
    (2, (False, GUIDED)),  # disarm
    (3, (True, Mode.ALT_HOLD)),  # depth hold, as ArduSub
    (4, (True, Mode.SURFACE)),  # surface
]


@pytest.mark.parametrize(
    ("action", "after"), GCS_LOSS, ids=[f"FS_GCS_ENABLE {a}" for a, _ in GCS_LOSS]
)
def test_losing_the_ground_station_takes_the_configured_action(stack, action, after):
    """Armed in GUIDED, the ground station falls silent for longer than FS_GCS_TIMEOUT: the
    vehicle says so and acts as FS_GCS_ENABLE says, CRITICAL until the link is back."""
    stack.sitl("--lockstep")
    stack.autopilot()
    stack.wait_heartbeat()
    assert param_set(stack, "FS_GCS_TIMEOUT", 1.0).param_value == 1.0
    assert param_set(stack, "FS_GCS_ENABLE", action).param_value == action
    stack.send_gcs_heartbeat()
    assert stack.set_mode(GUIDED).result == 0
    assert stack.arm().result == 0
    stack.send_gcs_heartbeat()  # then silence
    if after is None:
        heard = _listen(stack, 3.0)  # three timeouts
        assert not [m.text for m in heard if m.get_type() == "STATUSTEXT" and "GCS" in m.text]
        beats = [m for m in heard if m.get_type() == "HEARTBEAT"]
        assert len(beats) >= 2
        assert all(_armed(m) and m.custom_mode == GUIDED for m in beats)
        assert all(m.system_status == M.MAV_STATE_ACTIVE for m in beats)
        return
    text = stack.recv("STATUSTEXT", 10.0, lambda m: "GCS lost" in m.text)
    assert text is not None
    hb = stack.recv("HEARTBEAT", 3.0)
    assert (_armed(hb), hb.custom_mode) == after
    assert hb.system_status == M.MAV_STATE_CRITICAL  # while the link is lost
    deadline, back = time.monotonic() + 10.0, None
    while back is None and time.monotonic() < deadline:
        stack.send_gcs_heartbeat()  # the link comes back, and stays
        back = stack.recv("HEARTBEAT", 0.3, lambda m: m.system_status != M.MAV_STATE_CRITICAL)
    assert back is not None
    assert back.system_status == (M.MAV_STATE_ACTIVE if after[0] else M.MAV_STATE_STANDBY)


def test_an_arm_after_a_silence_is_contact_and_is_not_undone_by_the_gcs_failsafe(stack):
    """FS_GCS_ENABLE 2 (disarm): a ground station silent for longer than the timeout arms
    before its first heartbeat (a `groundstation arm` started later does); the ARM was
    accepted and undone by the failsafe in the same instant."""
    sim = stack.sitl("--lockstep")
    ap = stack.autopilot()
    stack.wait_heartbeat()
    assert param_set(stack, "FS_GCS_TIMEOUT", 1.0).param_value == 1.0
    assert param_set(stack, "FS_GCS_ENABLE", 2).param_value == 2
    stack.set_mode(POSHOLD)
    stack.send_gcs_heartbeat()  # heard once (a `groundstation param set` run), then
    time.sleep(2.5)  # silence
    assert stack.arm().result == 0
    end, armed = time.time() + 2.5, []
    while time.time() < end:
        stack.send_gcs_heartbeat()  # the ground station keeps talking from now on
        msg = stack.gcs().recv_match(type=["HEARTBEAT", "STATUSTEXT"], blocking=True, timeout=0.2)
        if msg is not None and msg.get_type() == "STATUSTEXT":
            assert "GCS lost" not in msg.text, msg.text
        elif msg is not None:
            armed.append(bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED))
    assert armed and all(armed)
    assert (ap.stop(), sim.stop()) == (0, 0)
