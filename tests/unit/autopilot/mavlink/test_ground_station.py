"""The vehicle's ground-station service in real MAVLink bytes: who may pilot, what counts as
contact, how modes are asked for and acknowledged, what the HEARTBEAT says."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe import FailsafeChange
from autopilot.core.pilot import Sticks
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from autopilot.mavlink.telemetry import build
from auvlink import __version__
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.statustext import TextAssembler
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle

M = mavlink
FIX = NavFix(0.0, 0.0, 0.0, 4.0, 0.0)


def packed_by(sysid: int):
    gcs = mavlink.MAVLink(None, sysid, 190)
    vehicle = mavlink.MAVLink(None, 1, 1)
    return lambda msg: vehicle.parse_buffer(msg.pack(gcs))[0]


class Station:
    def __init__(self, identity: str = "ardupilot") -> None:
        self.v = Onboard.build(load_vehicle("auv"), identity=identity)
        self.gs = GroundStationService(self.v)
        self.v.failsafes.fix_received(0.0)

    def send(self, msg, sysid: int = 255, now: float = 0.0):
        return self.gs.handle(packed_by(sysid)(msg), now)


def texts(out) -> list[str]:
    assembler = TextAssembler()
    pack = packed_by(1)
    joined = (assembler.add(pack(m)) for m in out if m.get_type() == "STATUSTEXT")
    return [t for t in joined if t is not None]


def manual_control(x=0, y=0, z=500, r=0, target=1):
    return M.MAVLink_manual_control_message(target, x, y, z, r, 0)


def test_only_sysid_mygcs_may_pilot_and_others_are_told_once():
    s = Station()
    s.send(manual_control(x=1000), sysid=255)
    assert s.v.commander.pilot.sticks.forward == 0.5
    told = texts(s.send(manual_control(x=-1000), sysid=245))  # MAVSDK's default id
    assert told == ["Pilot input from system 245 ignored: SYSID_MYGCS is 255"]
    assert texts(s.send(manual_control(x=-1000), sysid=245)) == []  # once
    assert s.v.commander.pilot.sticks.forward == 0.5
    s.v.params.set("SYSID_MYGCS", 245)
    s.send(manual_control(x=-1000), sysid=245)
    assert s.v.commander.pilot.sticks.forward == -0.5


def test_pilot_input_for_another_vehicle_is_not_taken():
    s = Station()
    s.send(manual_control(x=1000, target=7))
    assert s.v.commander.pilot.sticks.neutral


def test_rc_override_channels_released_and_clamped_with_a_text_once():
    s = Station()
    chans = [0] * 18
    chans[4], chans[5], chans[2] = 1700, 3000, 65535  # 5 forward, 6 lateral (out), 3 released
    msg = M.MAVLink_rc_channels_override_message(1, 1, *chans)
    said = texts(s.send(msg))
    assert s.v.commander.pilot.sticks == Sticks(forward=0.5, lateral=1.0, throttle=0.0, yaw=0.0)
    assert said == ["RC override clamped to 1100-1900 us (channel 6: 3000)"]
    assert texts(s.send(msg)) == []  # a stream says it once


def test_any_message_from_mygcs_is_contact_and_others_are_not():
    s = Station()
    fs = s.v.failsafes
    heartbeat = M.MAVLink_heartbeat_message(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)
    s.send(heartbeat, 245, 1.0)
    assert fs.last_gcs == float("-inf")
    s.send(M.MAVLink_param_request_list_message(1, 1), 255, 2.0)
    assert fs.last_gcs == 2.0


@pytest.mark.parametrize("mode", [m for m in Mode if m is not Mode.AUTO])  # AUTO: a mission
def test_every_flown_mode_is_entered_by_set_mode_and_acked_as_command_11(mode):
    s = Station()
    s.v.output = s.v.controller.observe(FIX)
    out = s.send(M.MAVLink_set_mode_message(1, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, int(mode)))
    ack = [m for m in out if m.get_type() == "COMMAND_ACK"]
    assert [(a.command, a.result) for a in ack] == [(11, M.MAV_RESULT_ACCEPTED)]
    assert s.v.commander.mode is mode


@pytest.mark.parametrize(("number", "name"), [(1, "ACRO"), (7, "CIRCLE"), (21, "SURFTRAK")])
def test_ardusub_modes_without_meaning_in_4dof_are_denied_with_a_text(number, name):
    s = Station()
    before = s.v.commander.mode
    ask = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_DO_SET_MODE, 0, 1, number, 0, 0, 0, 0, 0)
    out = s.send(ask)
    ack = [m for m in out if m.get_type() == "COMMAND_ACK"][0]
    assert ack.result == M.MAV_RESULT_DENIED and s.v.commander.mode is before
    assert texts(out) and str(number) in texts(out)[0]


@pytest.mark.parametrize(
    ("identity", "autopilot"),
    [("ardupilot", M.MAV_AUTOPILOT_ARDUPILOTMEGA), ("generic", M.MAV_AUTOPILOT_GENERIC)],
)
def test_the_heartbeat_says_the_identity(identity, autopilot):
    hb = build("HEARTBEAT", Station(identity).v)
    assert (hb.type, hb.autopilot) == (M.MAV_TYPE_SUBMARINE, autopilot)


def test_autopilot_version_claims_what_the_vehicle_speaks():
    version = build("AUTOPILOT_VERSION", Station().v)
    caps = version.capabilities
    for bit in (
        M.MAV_PROTOCOL_CAPABILITY_MISSION_INT,
        M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT,
        M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET,
        M.MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        M.MAV_PROTOCOL_CAPABILITY_FTP,  # @PARAM/param.pck
    ):
        assert caps & bit
    assert not caps & M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE


def test_autopilot_version_is_ardusub_4_5_as_a_dev_build_with_the_project_s_own_beside():
    """QGroundControl's ArduSub pages need 4.x-era firmware, and it nags about an OFFICIAL
    build older than the latest stable one: the vehicle says ArduSub 4.5.0, DEV, and keeps its
    own version in flight_custom_version, where ArduPilot puts its git hash."""
    version = build("AUTOPILOT_VERSION", Station().v)
    assert version.flight_sw_version == 0x04050000
    assert version.flight_sw_version & 0xFF == M.FIRMWARE_VERSION_TYPE_DEV
    assert bytes(version.flight_custom_version).rstrip(b"\0").decode() == __version__


def test_do_set_home_here_or_at_a_place_and_home_position_follows():
    s = Station()
    s.v.output = s.v.controller.observe(NavFix(0.0, 3.0, -4.0, 6.0, 0.0))
    here = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_DO_SET_HOME, 0, 1, 0, 0, 0, 0, 0, 0)
    out = s.send(here)
    ack = [m for m in out if m.get_type() == "COMMAND_ACK"][0]
    home = [m for m in out if m.get_type() == "HOME_POSITION"][0]
    assert ack.result == M.MAV_RESULT_ACCEPTED
    assert (home.x, home.y, home.z) == pytest.approx((3.0, -4.0, 6.0), abs=1e-4)
    place = s.v.origin.to_geodetic(10.0, 20.0, 2.0)
    there = M.MAVLink_command_int_message(
        1, 1, M.MAV_FRAME_GLOBAL, M.MAV_CMD_DO_SET_HOME, 0, 0, 0, 0, 0, 0,
        round(place.lat * 1e7), round(place.lon * 1e7), place.alt,
    )  # fmt: skip
    s.send(there)
    assert s.v.commander.home == pytest.approx((10.0, 20.0, 2.0), abs=0.02)
    nan = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_DO_SET_HOME, 0, float("nan"), 0, 0, 0, 0, 0, 0
    )
    refused = [m for m in s.send(nan) if m.get_type() == "COMMAND_ACK"][0]
    assert refused.result == M.MAV_RESULT_DENIED
    assert s.v.commander.home == pytest.approx((10.0, 20.0, 2.0), abs=0.02)


@pytest.mark.parametrize("msgid", [435, 397, 395, 999_999])
def test_a_message_the_vehicle_cannot_send_is_failed_with_the_ack_alone(msgid):
    """QGroundControl asks every vehicle for AVAILABLE_MODES (435), COMPONENT_METADATA (397)
    and COMPONENT_INFORMATION (395) at connect and reads any NOTICE or worse aloud: the answer
    is ArduPilot's for an id it has no sender for (GCS_Common.cpp), FAILED and no STATUSTEXT."""
    request = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, msgid, 0, 0, 0, 0, 0, 0
    )
    out = Station().send(request)
    assert [m.get_type() for m in out] == ["COMMAND_ACK"]
    assert (out[0].command, out[0].result) == (M.MAV_CMD_REQUEST_MESSAGE, M.MAV_RESULT_FAILED)


def test_a_message_with_nothing_to_report_yet_is_failed_without_a_text():
    """ATTITUDE is built from the estimate: before the first fix there is none to send."""
    s = Station()
    assert build("ATTITUDE", s.v) is None
    request = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, M.MAVLINK_MSG_ID_ATTITUDE, 0, 0, 0, 0, 0, 0
    )
    out = s.send(request)
    assert [(m.get_type(), m.result) for m in out] == [("COMMAND_ACK", M.MAV_RESULT_FAILED)]


@pytest.mark.parametrize("param1", [float("nan"), float("inf"), -1.0, 30.5])
def test_a_request_message_whose_param1_is_no_message_id_is_denied_with_why(param1):
    request = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, param1, 0, 0, 0, 0, 0, 0
    )
    out = Station().send(request)
    assert texts(out) == [f"param1 {param1:g} is not a message id"]
    assert out[-1].result == M.MAV_RESULT_DENIED


def buttons_frame(low: int = 0, high: int = 0):
    """MANUAL_CONTROL as QGroundControl packs it: sticks neutral, buttons 0-15 in ``buttons``,
    16-31 in the ``buttons2`` extension."""
    return M.MAVLink_manual_control_message(1, 0, 0, 500, 0, low, high)


def heartbeats(out):
    return [m for m in out if m.get_type() == "HEARTBEAT"]


@pytest.mark.timeout(10)
def test_the_gamepads_buttons_arm_change_mode_and_disarm_with_a_text_each():
    s = Station()
    s.v.output = s.v.controller.observe(FIX)
    assert texts(s.send(buttons_frame(1 << 6))) == ["Armed"]  # ArduSub's default: arm
    assert s.v.commander.armed
    assert texts(s.send(buttons_frame(1 << 2))) == ["Mode ALT_HOLD"]
    assert s.v.commander.mode is Mode.ALT_HOLD
    assert texts(s.send(buttons_frame(1 << 4))) == ["Disarmed"]
    assert not s.v.commander.armed


@pytest.mark.timeout(10)
def test_a_button_in_buttons2_acts_and_the_gain_reaches_pilotgain():
    s = Station()
    s.v.params.set("BTN17_FUNCTION", 42)  # gain_inc on button 17
    assert texts(s.send(buttons_frame(high=1 << 1))) == ["#Gain is 75%"]
    gain = build("NAMED_VALUE_FLOAT", s.v)
    assert (gain.name, gain.value) == ("PilotGain", 0.75)
    assert s.v.params.get("JS_GAIN_DEFAULT") == 0.5  # the parameter is where it was


@pytest.mark.timeout(10)
def test_setting_a_button_to_a_function_the_vehicle_lacks_is_refused_naming_it():
    s = Station()
    ask = M.MAVLink_param_set_message(1, 1, b"BTN9_SFUNCTION", 45, M.MAV_PARAM_TYPE_INT8)
    out = s.send(ask)
    said = texts(out)
    assert len(said) == 1 and "trim_roll_dec (45)" in said[0] and said[0].startswith("Refused")
    value = [m for m in out if m.get_type() == "PARAM_VALUE"][0]
    assert value.param_value == 0  # the old value, kept
    assert s.v.params.get("BTN9_SFUNCTION") == 0
    relay = M.MAVLink_param_set_message(1, 1, b"BTN9_SFUNCTION", 53, M.MAV_PARAM_TYPE_INT8)
    assert texts(s.send(relay)) == ["Refused BTN9_SFUNCTION: 53 is out of range [0, 48]"]
    assert s.v.params.get("BTN9_SFUNCTION") == 0


@pytest.mark.timeout(10)
def test_a_mode_or_arming_change_is_heard_in_a_heartbeat_at_the_next_tick():
    s = Station()
    s.v.output = s.v.controller.observe(FIX)
    assert len(heartbeats(s.gs.tick(0.0))) == 1  # the 1 Hz stream's first
    assert heartbeats(s.gs.tick(0.1)) == []
    ask = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
    )
    s.send(ask, now=0.2)
    (hb,) = heartbeats(s.gs.tick(0.2))  # at once, not at 1.0
    assert hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    s.send(buttons_frame(1 << 2), now=0.3)  # the depth-hold button
    (hb,) = heartbeats(s.gs.tick(0.3))
    assert hb.custom_mode == Mode.ALT_HOLD
    assert heartbeats(s.gs.tick(0.5)) == []
    assert len(heartbeats(s.gs.tick(1.0))) == 1  # the schedule, as it was


@pytest.mark.timeout(10)
def test_a_failsafes_disarm_is_heard_at_the_next_tick_too():
    s = Station()
    s.v.output = s.v.controller.observe(FIX)
    s.v.commander.arm()
    s.gs.tick(0.0)
    s.v.commander.failsafe(FailsafeChange("pilot", True, "Lost manual control"))  # FS_PILOT_INPUT 2
    (hb,) = heartbeats(s.gs.tick(0.4))
    assert not hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
