"""GUIDED targets as scripts and ground stations send them, in real MAVLink bytes: every
type_mask and frame is either flown as ArduSub flies it (checked on the reference the loops
would track) or refused with a STATUSTEXT, never flown as something else."""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from auvlink.geo import GeoOrigin
from auvlink.mavlink.modes import Mode
from auvlink.mavlink.statustext import TextAssembler
from auvlink.records import NavFix
from auvlink.vehicle import load_vehicle

M = mavlink
HERE = NavFix(0.0, 10.0, 20.0, 5.0, math.pi / 2)  # facing east
POS, VEL, ACC = 0b111, 0b111 << 3, 0b111 << 6
YAW, YAW_RATE, FORCE = 1 << 10, 1 << 11, 1 << 9
ONLY_POS = VEL | ACC | YAW | YAW_RATE
ONLY_VEL = POS | ACC | YAW | YAW_RATE
GCS = mavlink.MAVLink(None, 255, 190)
VEHICLE = mavlink.MAVLink(None, 1, 1)


def wire(msg):
    """The message as the other end parses it (packed by one MAVLink object, parsed by the
    other)."""
    return VEHICLE.parse_buffer(msg.pack(GCS))[0]


class Vehicle:
    """A vehicle in a mode, armed, with an estimate at HERE, and its ground-station service."""

    def __init__(self, mode: Mode = Mode.GUIDED) -> None:
        self.v = Onboard.build(load_vehicle("auv"))
        self.gs = GroundStationService(self.v)
        self.v.failsafes.fix_received(0.0)
        self.v.output = self.v.controller.observe(HERE)
        self.v.commander.observe(self.v.output.position)
        assert self.v.commander.set_mode(mode).accepted and self.v.commander.arm().accepted
        self.t = 0.0
        self.ref = self.v.commander.reference(self.t, HERE)

    def send(self, msg) -> list[str]:
        """The texts the vehicle answers with, joined from their chunks as clients do."""
        out = self.gs.handle(wire(msg), self.t)
        assembler = TextAssembler()
        joined = (assembler.add(wire(m)) for m in out if m.get_type() == "STATUSTEXT")
        return [text for text in joined if text is not None]

    def fly(self, seconds: float):
        for _ in range(round(seconds * 100)):
            self.t += 0.01
            self.ref = self.v.commander.reference(self.t, HERE)
        return self.ref


def local(frame, mask, x=0.0, y=0.0, z=0.0, vx=0.0, vy=0.0, vz=0.0, yaw=0.0, rate=0.0):
    return M.MAVLink_set_position_target_local_ned_message(
        0, 1, 1, frame, mask, x, y, z, vx, vy, vz, 0, 0, 0, yaw, rate
    )


def global_int(frame, mask, lat=0, lon=0, alt=0.0, vx=0.0, vy=0.0, vz=0.0, yaw=0.0):
    return M.MAVLink_set_position_target_global_int_message(
        0, 1, 1, frame, mask, lat, lon, alt, vx, vy, vz, 0, 0, 0, yaw, 0
    )


@pytest.mark.parametrize(
    ("frame", "expected"),
    [
        (M.MAV_FRAME_LOCAL_NED, (1.0, 2.0, 3.0)),
        (M.MAV_FRAME_LOCAL_OFFSET_NED, (11.0, 22.0, 8.0)),
        (M.MAV_FRAME_BODY_NED, (10.0 - 2.0, 20.0 + 1.0, 8.0)),  # x forward = east here
        (M.MAV_FRAME_BODY_OFFSET_NED, (8.0, 21.0, 8.0)),
    ],
)
def test_a_position_target_is_flown_to_in_each_local_frame(frame, expected):
    vehicle = Vehicle()
    assert vehicle.send(local(frame, ONLY_POS, 1.0, 2.0, 3.0)) == []
    assert vehicle.fly(120.0).pos[:3] == pytest.approx(expected, abs=1e-3)


def test_a_velocity_only_target_moves_at_the_velocity_and_never_toward_the_origin():
    """x = y = z = 0 with the position ignored, as MAVSDK and scripts send it: it was flown as
    a position target, to the origin at the surface."""
    vehicle = Vehicle()
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, ONLY_VEL, vx=0.2)) == []
    ref = vehicle.fly(2.0)
    assert ref.vel[0] == pytest.approx(0.2, abs=1e-6) and ref.pos[2] == pytest.approx(5.0)
    assert ref.pos[0] > 10.0  # away from the origin, at 0.2 m/s


def test_a_body_frame_velocity_is_rotated_by_the_heading():
    vehicle = Vehicle()
    assert vehicle.send(local(M.MAV_FRAME_BODY_NED, ONLY_VEL, vx=0.3)) == []
    ref = vehicle.fly(3.0)
    assert ref.vel[:3] == pytest.approx((0.0, 0.3, 0.0), abs=1e-6)  # forward is east


def test_position_and_velocity_is_a_moving_target():
    vehicle = Vehicle()
    mask = ACC | YAW | YAW_RATE
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, mask, 10.0, 20.0, 5.0, vy=0.1)) == []
    ref = vehicle.fly(60.0)
    assert ref.vel[1] == pytest.approx(0.1, abs=1e-3) and ref.pos[1] == pytest.approx(26.0, abs=0.1)


def test_yaw_and_yaw_rate_are_honoured():
    vehicle = Vehicle()
    yaw_only = POS | VEL | ACC | YAW_RATE
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, yaw_only, yaw=0.0)) == []
    assert vehicle.fly(30.0).pos[3] == pytest.approx(0.0, abs=1e-3)
    rate_only = POS | VEL | ACC | YAW
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, rate_only, rate=0.1)) == []
    assert vehicle.fly(2.5).vel[3] == pytest.approx(0.1, abs=1e-6)


def test_a_depth_alone_moves_only_the_depth():
    vehicle = Vehicle()
    z_only = 0b011 | VEL | ACC | YAW | YAW_RATE
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, z_only, z=9.0)) == []
    ref = vehicle.fly(60.0)
    assert ref.pos == pytest.approx((10.0, 20.0, 9.0, math.pi / 2), abs=1e-3)


@pytest.mark.parametrize(
    ("frame", "mask", "why"),
    [
        (M.MAV_FRAME_LOCAL_ENU, ONLY_POS, "frame"),
        (M.MAV_FRAME_GLOBAL_INT, ONLY_POS, "frame"),
        (M.MAV_FRAME_LOCAL_NED, POS | VEL | YAW | YAW_RATE, "acceleration"),
        (M.MAV_FRAME_LOCAL_NED, POS | VEL | YAW | YAW_RATE | FORCE, "acceleration"),
        (M.MAV_FRAME_LOCAL_NED, (POS & ~0b001) | VEL | ACC | YAW | YAW_RATE, "together"),
        (M.MAV_FRAME_LOCAL_NED, POS | (VEL & ~0b001000) | ACC | YAW | YAW_RATE, "together"),
        (M.MAV_FRAME_LOCAL_NED, POS | VEL | ACC | YAW | YAW_RATE, "sets nothing"),
    ],
)
def test_what_is_not_flown_is_refused_out_loud_and_changes_nothing(frame, mask, why):
    vehicle = Vehicle()
    before = vehicle.fly(1.0)
    texts = vehicle.send(local(frame, mask, 1.0, 2.0, 3.0, 0.1, 0.1, 0.1))
    assert len(texts) == 1 and "refused" in texts[0] and why in texts[0]
    after = vehicle.fly(10.0)
    assert after.pos == pytest.approx(before.pos)


def test_the_force_bit_is_ignored_as_ardusub_ignores_it():
    """DroneKit's guide (goto_position_target_global_int) sends type_mask 0x0FF8: the FORCE bit
    set, accelerations, velocity, yaw and yaw rate ignored. It is a position target."""
    vehicle = Vehicle()
    goal = GeoOrigin().to_geodetic(30.0, -40.0, 6.0)
    msg = global_int(
        M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 0x0FF8, round(goal.lat * 1e7), round(goal.lon * 1e7),
        goal.alt,
    )  # fmt: skip
    assert vehicle.send(msg) == []
    assert vehicle.fly(400.0).pos[:3] == pytest.approx((30.0, -40.0, 6.0), abs=0.02)
    assert vehicle.send(local(M.MAV_FRAME_LOCAL_NED, ONLY_POS | FORCE, 1.0, 2.0, 3.0)) == []
    assert vehicle.fly(400.0).pos[:3] == pytest.approx((1.0, 2.0, 3.0), abs=0.02)


def test_a_target_outside_guided_is_refused():
    vehicle = Vehicle(Mode.POSHOLD)
    texts = vehicle.send(local(M.MAV_FRAME_LOCAL_NED, ONLY_POS, 1.0, 2.0, 3.0))
    assert texts == ["Position target ignored: not in GUIDED"]
    assert vehicle.fly(10.0).pos == pytest.approx((10.0, 20.0, 5.0, math.pi / 2))


def test_ardusub_depth_script_sets_the_depth_target_in_alt_hold():
    """ArduSub's documented script: GLOBAL_INT, type_mask 0xdfe, lat = lon = 0, alt = -depth."""
    vehicle = Vehicle(Mode.ALT_HOLD)
    assert vehicle.send(global_int(M.MAV_FRAME_GLOBAL_INT, 0xDFE, alt=-12.0)) == []
    assert vehicle.fly(60.0).pos[2] == pytest.approx(12.0, abs=1e-3)
    strict = 0b011 | VEL | ACC | YAW | YAW_RATE  # z alone, by the bits
    assert vehicle.send(global_int(M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, strict, alt=-3.0)) == []
    assert vehicle.fly(60.0).pos[2] == pytest.approx(3.0, abs=1e-3)


def test_a_global_position_target_is_converted_about_the_origin():
    vehicle = Vehicle()
    goal = GeoOrigin().to_geodetic(30.0, -40.0, 6.0)
    msg = global_int(
        M.MAV_FRAME_GLOBAL_INT, ONLY_POS, round(goal.lat * 1e7), round(goal.lon * 1e7), goal.alt
    )
    assert vehicle.send(msg) == []
    assert vehicle.fly(400.0).pos[:3] == pytest.approx((30.0, -40.0, 6.0), abs=0.02)


def test_a_global_target_ten_thousand_km_away_is_refused():
    vehicle = Vehicle()
    texts = vehicle.send(
        global_int(M.MAV_FRAME_GLOBAL_INT, ONLY_POS, -300_000_000, 450_000_000, -5)
    )
    assert len(texts) == 1 and "range" in texts[0]


def test_set_attitude_target_sets_the_heading_and_ignores_roll_and_pitch():
    vehicle = Vehicle(Mode.ALT_HOLD)
    half = math.radians(30.0) / 2.0  # heading 30 degrees, with a roll the vehicle cannot have
    roll = math.radians(20.0) / 2.0
    q = [
        math.cos(half) * math.cos(roll),
        math.sin(roll) * math.cos(half),
        0.0,
        math.sin(half) * math.cos(roll),
    ]
    msg = M.MAVLink_set_attitude_target_message(0, 1, 1, 0b0100_0111, q, 0, 0, 0, 0.5)
    assert vehicle.send(msg) == []
    assert vehicle.fly(30.0).pos[3] == pytest.approx(math.radians(30.0), abs=0.02)
    bad = M.MAVLink_set_attitude_target_message(0, 1, 1, 0b0100_0111, [math.nan] * 4, 0, 0, 0, 0.5)
    assert vehicle.send(bad) == ["Attitude target refused: the quaternion is not a rotation"]


def reposition_result(vehicle: Vehicle, north_m: float, east_m: float, depth_m: float) -> int:
    """The COMMAND_ACK result of a DO_REPOSITION (COMMAND_INT, CHANGE_MODE) to a local point."""
    goal = GeoOrigin().to_geodetic(north_m, east_m, depth_m)
    msg = M.MAVLink_command_int_message(
        1, 1, M.MAV_FRAME_GLOBAL_INT, M.MAV_CMD_DO_REPOSITION, 0, 0,
        -1, M.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE, 0, math.nan,
        round(goal.lat * 1e7), round(goal.lon * 1e7), goal.alt,
    )  # fmt: skip
    out = vehicle.gs.handle(wire(msg), 0.0)
    return [m for m in out if m.get_type() == "COMMAND_ACK"][0].result


def test_do_reposition_enters_guided_and_goes_there():
    vehicle = Vehicle(Mode.POSHOLD)
    assert reposition_result(vehicle, 15.0, 25.0, 7.0) == M.MAV_RESULT_ACCEPTED
    assert vehicle.v.commander.mode is Mode.GUIDED
    assert vehicle.fly(200.0).pos[:3] == pytest.approx((15.0, 25.0, 7.0), abs=0.02)


def test_do_reposition_without_the_mode_flag_outside_guided_is_denied():
    vehicle = Vehicle(Mode.POSHOLD)
    msg = M.MAVLink_command_long_message(
        1, 1, M.MAV_CMD_DO_REPOSITION, 0, -1, 0, 0, 0, 36.7, -122.1, -2
    )
    out = vehicle.gs.handle(wire(msg), 0.0)
    ack = [m for m in out if m.get_type() == "COMMAND_ACK"][0]
    assert ack.result == M.MAV_RESULT_DENIED and vehicle.v.commander.mode is Mode.POSHOLD


@pytest.mark.parametrize(
    ("north_m", "depth_m", "armed"),
    [(370_000.0, 7.0, True), (15.0, 5000.0, True), (15.0, 7.0, False)],
    ids=["370 km away", "5000 m deep", "disarmed"],
)
def test_a_refused_do_reposition_changes_nothing(north_m, depth_m, armed):
    vehicle = Vehicle(Mode.POSHOLD)
    if not armed:
        vehicle.v.commander.disarm()
    before = vehicle.fly(1.0)
    assert reposition_result(vehicle, north_m, 25.0, depth_m) == M.MAV_RESULT_DENIED
    assert vehicle.v.commander.mode is Mode.POSHOLD
    after = vehicle.fly(1.0)
    assert (after is None) is (before is None)
    if armed:
        assert after.pos == pytest.approx(before.pos, abs=1e-9)


def test_a_depth_target_with_a_heading_that_is_no_number_changes_nothing():
    vehicle = Vehicle(Mode.ALT_HOLD)
    before = vehicle.fly(1.0).pos
    texts = vehicle.send(
        local(M.MAV_FRAME_LOCAL_NED, 0b011 | VEL | ACC | YAW_RATE, z=9.0, yaw=math.nan)
    )
    assert len(texts) == 1 and "heading" in texts[0]
    assert vehicle.fly(5.0).pos == pytest.approx(before, abs=1e-6, nan_ok=True)


def guided_goto(lat: float, lon: float, alt: float, frame=M.MAV_FRAME_GLOBAL_RELATIVE_ALT):
    """DroneKit's simple_goto: MISSION_ITEM, seq 0, current = 2, param4 = 0."""
    return M.MAVLink_mission_item_message(
        1, 0, 0, frame, M.MAV_CMD_NAV_WAYPOINT, 2, 0, 0, 0, 0, 0, lat, lon, alt
    )


def mission_acks(vehicle: Vehicle, msg) -> list[int]:
    return [
        m.type for m in vehicle.gs.handle(wire(msg), vehicle.t) if m.get_type() == "MISSION_ACK"
    ]


def test_a_mission_item_with_current_2_is_a_guided_go_to_acked_accepted():
    vehicle = Vehicle()
    goal = GeoOrigin().to_geodetic(30.0, -40.0, 6.0)
    assert mission_acks(vehicle, guided_goto(goal.lat, goal.lon, -6.0)) == [M.MAV_MISSION_ACCEPTED]
    north, east, down = vehicle.fly(400.0).pos[:3]  # MISSION_ITEM's float32 degrees: ~0.1 m
    assert (north, east) == pytest.approx((30.0, -40.0), abs=0.3) and down == pytest.approx(6.0)
    assert not vehicle.v.missions.items  # no part of the stored mission


def test_a_relative_altitude_is_above_home_as_ardusub_reads_it():
    vehicle = Vehicle()
    assert vehicle.v.commander.set_home((0.0, 0.0, 4.0)).accepted
    goal = GeoOrigin().to_geodetic(10.0, 20.0, 0.0)
    assert mission_acks(vehicle, guided_goto(goal.lat, goal.lon, -2.0)) == [M.MAV_MISSION_ACCEPTED]
    assert vehicle.fly(300.0).pos[2] == pytest.approx(6.0, abs=0.02)  # 2 m below home
    absolute = guided_goto(goal.lat, goal.lon, -2.0, M.MAV_FRAME_GLOBAL)
    assert mission_acks(vehicle, absolute) == [M.MAV_MISSION_ACCEPTED]
    assert vehicle.fly(300.0).pos[2] == pytest.approx(2.0, abs=0.02)  # 2 m below the surface


@pytest.mark.parametrize(
    ("mode", "north_m", "alt", "why"),
    [
        (Mode.POSHOLD, 10.0, -5.0, "not in GUIDED"),
        (Mode.GUIDED, 10.0, -5000.0, "depth"),
        (Mode.GUIDED, 9e6, -5.0, "range"),
    ],
)
def test_a_guided_go_to_ardusub_refuses_is_a_mission_error_and_changes_nothing(
    mode, north_m, alt, why
):
    vehicle = Vehicle(mode)
    before = vehicle.fly(1.0)
    goal = GeoOrigin().to_geodetic(min(north_m, 1e5), 0.0, 0.0)
    lat = goal.lat if north_m < 1e6 else 89.0
    out = vehicle.gs.handle(wire(guided_goto(lat, goal.lon, alt)), vehicle.t)
    assert [m.type for m in out if m.get_type() == "MISSION_ACK"] == [M.MAV_MISSION_ERROR]
    texts = [m.text for m in out if m.get_type() == "STATUSTEXT"]
    assert texts and why in " ".join(texts)
    assert vehicle.fly(10.0).pos == pytest.approx(before.pos)
