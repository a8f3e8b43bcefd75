"""ArduPilot's mission convention on the wire: item 0 is home, every number a MAVLink seq.

A whole vehicle (``Onboard.build``) behind its ground-station service, driven with real
MAVLink 2 bytes: uploads, downloads, MISSION_START, DO_SET_MISSION_CURRENT and the progress
messages a flight sends, under both conventions.
"""

from __future__ import annotations

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink import reports
from autopilot.mavlink.ground_station import GroundStationService
from autopilot.mavlink.onboard import Onboard
from auvlink.mavlink.mission_items import MISSION, home_item, item_to_message
from auvlink.mavlink.modes import Mode
from auvlink.records import NavFix, RawMissionItem
from auvlink.vehicle import load_vehicle

M = mavlink
VEHICLE = load_vehicle("auv")


class Link:
    """A ground station (255/190) and the vehicle's service, as bytes both ways."""

    def __init__(self, home_item: bool) -> None:
        self.v = Onboard.build(VEHICLE, identity="ardupilot" if home_item else "generic")
        self.service = GroundStationService(self.v)
        self.gcs = M.MAVLink(None, 255, 190)
        self.vehicle = M.MAVLink(None, 1, 1)
        self.now = 0.0

    def send(self, msg) -> list:
        self.now += 0.01
        parsed = self.vehicle.parse_buffer(msg.pack(self.gcs))[0]
        return self.back(self.service.handle(parsed, self.now))

    def back(self, messages) -> list:
        return [self.gcs.parse_buffer(m.pack(self.vehicle))[0] for m in messages]

    def upload(self, items: list[RawMissionItem]) -> list:
        """The whole upload; every answer to the last item (the ACK and any STATUSTEXT)."""
        answers = self.send(M.MAVLink_mission_count_message(1, 1, len(items), MISSION))
        while answers and answers[-1].get_type() in ("MISSION_REQUEST", "MISSION_REQUEST_INT"):
            answers = self.send(item_to_message(items[answers[-1].seq], 1, 1))
        return answers

    def download(self) -> list:
        (count,) = self.send(M.MAVLink_mission_request_list_message(1, 1, MISSION))
        return [
            self.send(M.MAVLink_mission_request_int_message(1, 1, seq, MISSION))[0]
            for seq in range(count.count)
        ]

    def arm(self) -> None:
        """Armed with a fresh fix, as the shell's first sample gives one."""
        self.v.failsafes.fix_received(0.0)
        assert self.v.commander.arm().accepted

    def start(self, first: float = 0, last: float = 0):
        """MAV_CMD_MISSION_START(first, last): its COMMAND_ACK."""
        return self.command(M.MAV_CMD_MISSION_START, first, last)[0]

    def command(self, command: int, *params: float):
        p = [*params, *[0.0] * (7 - len(params))]
        answers = self.send(M.MAVLink_command_long_message(1, 1, command, 0, *p))
        return next(m for m in answers if m.get_type() == "COMMAND_ACK"), answers

    def fly(self, seconds: float, dt: float = 0.05) -> list:
        """An ideal vehicle on the reference; the progress messages the flight sends."""
        c, out = self.v.commander, []
        fix = NavFix(0.0, 0.0, 0.0, 0.0, 0.0)
        for k in range(int(seconds / dt)):
            t = k * dt
            self.v.failsafes.fix_received(t)
            self.v.sim_t = t
            ref = c.reference(t, fix)
            if ref is not None:
                fix = NavFix(t, *ref.pos)
            out += self.back(reports.mission_progress(self.v))
        return out


def local(seq: int, command: int, params=(0.0, 0.0, 0.0, math.nan), xyz=(0.0, 0.0, 0.0)):
    x, y, z = xyz
    return RawMissionItem(seq, M.MAV_FRAME_LOCAL_NED, command, *params, x * 1e4, y * 1e4, z)


def with_home(*items: RawMissionItem) -> list[RawMissionItem]:
    """QGC's way: its planned home (a land altitude, not where the vehicle is) in row 0."""
    return [home_item(36.0, -121.0, 35.0), *items]


WP = M.MAV_CMD_NAV_WAYPOINT
SURVEY = [
    local(1, WP, xyz=(4.0, 0.0, 2.0)),
    local(2, WP, xyz=(4.0, 4.0, 2.0)),
    local(3, M.MAV_CMD_DO_JUMP, (1.0, 1.0, 0.0, 0.0)),
    local(4, M.MAV_CMD_NAV_LOITER_TIME, (2.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
]


def accepted(answers) -> bool:
    return answers[-1].get_type() == "MISSION_ACK" and answers[-1].type == M.MAV_MISSION_ACCEPTED


def test_item_0_is_stored_as_sent_but_downloads_as_the_vehicles_home():
    link = Link(home_item=True)
    assert accepted(link.upload(with_home(*SURVEY)))
    assert link.v.missions.items[0].x == 36.0e7  # kept as sent, as AP_Mission stores it
    assert link.v.commander.mission.first_seq == 1 and len(link.v.commander.mission) == 4
    got = link.download()
    assert [m.seq for m in got] == [0, 1, 2, 3, 4]
    home = got[0]
    assert (home.frame, home.command) == (M.MAV_FRAME_GLOBAL, WP)
    origin = link.v.origin
    assert (home.x, home.y, home.z) == (round(origin.lat * 1e7), round(origin.lon * 1e7), 0.0)
    assert [m.command for m in got[1:]] == [i.command for i in SURVEY]


def test_home_can_be_read_without_a_mission():
    link = Link(home_item=True)
    (count,) = link.send(M.MAVLink_mission_request_list_message(1, 1, MISSION))
    assert count.count == 0
    (home,) = link.send(M.MAVLink_mission_request_int_message(1, 1, 0, MISSION))
    assert home.get_type() == "MISSION_ITEM_INT" and home.seq == 0


def test_progress_is_reported_in_mavlink_seqs():
    link = Link(home_item=True)
    assert accepted(link.upload(with_home(*SURVEY)))
    link.arm()
    assert link.start().result == M.MAV_RESULT_ACCEPTED
    out = link.fly(200.0)
    current = [m.seq for m in out if m.get_type() == "MISSION_CURRENT"]
    reached = [m.seq for m in out if m.get_type() == "MISSION_ITEM_REACHED"]
    assert [s for i, s in enumerate(current) if i == 0 or s != current[i - 1]] == [1, 2, 1, 2, 4]
    assert reached == [1, 2, 1, 2, 4]
    complete = [
        m
        for m in out
        if m.get_type() == "MISSION_CURRENT" and m.mission_state == M.MISSION_STATE_COMPLETE
    ]
    assert complete and complete[0].seq == 4 and complete[0].total == 5
    assert any(m.get_type() == "STATUSTEXT" and "Jump 1/1" in m.text for m in out)


def test_the_generic_convention_flies_item_0():
    link = Link(home_item=False)
    items = [local(i, WP, xyz=(2.0 * (i + 1), 0.0, 1.0)) for i in range(2)]
    assert accepted(link.upload(items))
    assert link.v.commander.mission.first_seq == 0
    assert link.download()[0].x == items[0].x  # item 0 is the item sent
    link.arm()
    link.start()
    reached = [m.seq for m in link.fly(60.0) if m.get_type() == "MISSION_ITEM_REACHED"]
    assert reached == [0, 1]


BAD = {
    "jump to itself": local(3, M.MAV_CMD_DO_JUMP, (3.0, 1.0, 0.0, 0.0)),
    "jump to a missing item": local(3, M.MAV_CMD_DO_JUMP, (9.0, 1.0, 0.0, 0.0)),
    "jump to home": local(3, M.MAV_CMD_DO_JUMP, (0.0, 1.0, 0.0, 0.0)),
    "NaN condition delay": local(3, M.MAV_CMD_CONDITION_DELAY, (math.nan, 0.0, 0.0, 0.0)),
    "negative loiter time": local(
        3, M.MAV_CMD_NAV_LOITER_TIME, (-4.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    ),
}


@pytest.mark.parametrize("bad", BAD.values(), ids=BAD.keys())
def test_a_refused_upload_says_why_and_the_mission_flying_is_unchanged(bad):
    link = Link(home_item=True)
    assert accepted(link.upload(with_home(*SURVEY)))
    link.arm()
    link.start()
    link.fly(3.0)
    flying = (link.v.commander.mission, link.v.commander._flight, link.v.missions.items)
    answers = link.upload(with_home(*SURVEY[:2], bad))
    assert answers[-1].type != M.MAV_MISSION_ACCEPTED
    assert answers[-1].type in (M.MAV_MISSION_INVALID_PARAM1,)
    texts = "".join(m.text for m in answers if m.get_type() == "STATUSTEXT")
    assert "item 3" in texts
    assert (link.v.commander.mission, link.v.commander._flight, link.v.missions.items) == flying
    assert link.v.commander.mode is Mode.AUTO


def test_mission_start_and_set_current_take_seqs_and_refuse_what_is_no_item():
    link = Link(home_item=True)
    assert accepted(link.upload(with_home(*SURVEY)))
    link.arm()
    assert link.start(9).result == M.MAV_RESULT_DENIED
    assert link.v.commander.mode is not Mode.AUTO
    assert link.start(0, 2).result == M.MAV_RESULT_DENIED  # stop after item 2: not flown
    assert link.start(2, 4).result == M.MAV_RESULT_ACCEPTED  # 4 is the last item: fine
    assert [m.seq for m in link.fly(1.0) if m.get_type() == "MISSION_CURRENT"][0] == 2
    ack, _ = link.command(M.MAV_CMD_DO_SET_MISSION_CURRENT, 7)
    assert ack.result == M.MAV_RESULT_DENIED
    ack, _ = link.command(M.MAV_CMD_DO_SET_MISSION_CURRENT, 4, 1)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    assert [m.seq for m in link.fly(1.0) if m.get_type() == "MISSION_CURRENT"][0] == 4
    answers = link.send(M.MAVLink_mission_set_current_message(1, 1, 1))
    assert [m.seq for m in answers if m.get_type() == "MISSION_CURRENT"] == [1]


def test_a_mission_set_home_moves_home_position_and_the_downloaded_item_0():
    link = Link(home_item=True)
    items = with_home(
        local(1, M.MAV_CMD_DO_SET_HOME, (0.0, 0.0, 0.0, 0.0), (10.0, -5.0, 2.0)),
        local(2, WP, xyz=(1.0, 0.0, 1.0)),
    )
    assert accepted(link.upload(items))
    link.arm()
    link.start()
    out = link.fly(2.0)
    (sent,) = [m for m in out if m.get_type() == "HOME_POSITION"]
    geo = link.v.origin.to_geodetic(10.0, -5.0, 2.0)
    assert (sent.latitude, sent.longitude) == (round(geo.lat * 1e7), round(geo.lon * 1e7))
    assert sent.altitude == -2000 and (sent.x, sent.y, sent.z) == pytest.approx((10, -5, 2))
    (home,) = link.send(M.MAVLink_mission_request_int_message(1, 1, 0, MISSION))
    assert (home.x, home.y, home.z) == (sent.latitude, sent.longitude, -2.0)
