"""Mission files: QGC WPL 110 and QGroundControl .plan, to and from the integer item form."""

from __future__ import annotations

import json
import math
import random
from dataclasses import replace

import pytest
from pymavlink import mavwp
from pymavlink.dialects.v20 import common as mavlink

from auvlink.cli import UserError
from auvlink.records import RawMissionItem
from groundstation.missionfile import (
    MissionFile,
    format_plan,
    format_wpl,
    parse_plan,
    parse_wpl,
    read_mission,
    write_mission,
)

GLOBAL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
LOCAL = mavlink.MAV_FRAME_LOCAL_NED
WP = mavlink.MAV_CMD_NAV_WAYPOINT

WPL_TEXT = (
    "QGC WPL 110\n"
    "0\t1\t3\t16\t0\t2\t0\tnan\t47.3977419\t8.5455938\t-5\t1\n"
    "# a comment line\n"
    "\n"
    "1\t0\t1\t18\t2\t0\t1.5\t0\t12.5\t-3.25\t20\t1\n"
    "2\t0\t2\t115\t90\t0\t0\t0\t0\t0\t0\t1\n"
)


def same(a: RawMissionItem, b: RawMissionItem) -> bool:
    return all(
        x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(vars(a).values(), vars(b).values(), strict=True)
    )


def test_wpl_is_read_into_the_integer_form():
    items = parse_wpl(WPL_TEXT)
    assert [it.seq for it in items] == [0, 1, 2]
    first, helix, yaw = items
    assert (first.frame, first.command, first.x, first.y) == (GLOBAL, WP, 473977419, 85455938)
    assert math.isnan(first.param4) and first.z == -5 and first.is_int
    assert (helix.command, helix.x, helix.y, helix.param3) == (18, 125000, -32500, 1.5)
    assert (yaw.frame, yaw.command, yaw.param1, yaw.x) == (mavlink.MAV_FRAME_MISSION, 115, 90, 0)


def test_wpl_round_trip_keeps_every_integer_exactly():
    rng = random.Random(7)
    items = [
        RawMissionItem(
            i,
            GLOBAL if i % 2 else LOCAL,
            WP,
            rng.uniform(0, 10),
            1.0,
            0.0,
            math.nan,
            rng.randint(-900_000_000, 900_000_000),
            rng.randint(-1_800_000_000, 1_800_000_000),
            rng.uniform(-1000, 0),
        )
        for i in range(50)
    ]
    again = parse_wpl(format_wpl(items))
    assert all(same(a, b) for a, b in zip(items, again, strict=True))


def test_wpl_from_and_for_pymavlink(tmp_path):
    loader = mavwp.MAVWPLoader()
    path = tmp_path / "mavwp.txt"
    path.write_text(format_wpl(parse_wpl(WPL_TEXT)))
    assert loader.load(str(path)) == 3
    assert loader.wp(0).x == pytest.approx(47.3977419) and loader.wp(1).command == 18
    saved = tmp_path / "saved.txt"
    loader.save(str(saved))
    items = read_mission(saved).items
    assert items[1].x == 125000 and items[0].x == pytest.approx(473977419, abs=10)


@pytest.mark.parametrize(
    ("text", "where", "what"),
    [
        ("", "mission.txt", "empty"),
        ('{"not": "a plan"}', "mission.txt", "fileType"),
        ("waypoints\n0 1 2\n", "mission.txt:1", "QGC WPL 110"),
        ("\nQGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t47\t8\n", "mission.txt:3", "found 10"),
        ("QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t47\t8\tdeep\t1\n", "mission.txt:2", "numbers"),
        ("QGC WPL 110\n1\t1\t3\t16\t0\t0\t0\t0\t47\t8\t0\t1\n", "mission.txt:2", "index 1"),
        ("QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\tnan\t8\t0\t1\n", "mission.txt:2", "finite"),
        ("QGC WPL 110\n0\t1\t1\t16\t0\t0\t0\t0\t1e9\t8\t0\t1\n", "mission.txt:2", "out of range"),
    ],
)
def test_files_that_are_not_missions_name_the_line(tmp_path, text, where, what):
    path = tmp_path / "mission.txt"
    path.write_text(text)
    with pytest.raises(UserError) as err:
        read_mission(path)
    message = str(err.value)
    assert message.startswith(f"{tmp_path}/{where}:")
    assert what in message


PLAN = {
    "fileType": "Plan",
    "version": 1,
    "groundStation": "QGroundControl",
    "mission": {
        "version": 2,
        "plannedHomePosition": [47.39, 8.54, 0],
        "items": [
            {
                "type": "SimpleItem",
                "autoContinue": True,
                "command": 16,
                "doJumpId": 1,
                "frame": 3,
                "params": [0, 0, 0, None, 47.3977419, 8.5455938, -10],
            },
            {
                "type": "SimpleItem",
                "autoContinue": False,
                "command": 16,
                "doJumpId": 2,
                "frame": 1,
                "params": [5, 1, 0, 90, 3.5, 4, 12],
            },
        ],
    },
}


def test_plan_is_read_with_null_as_nan():
    items = parse_plan(json.dumps(PLAN)).items
    assert (items[0].x, items[0].y, items[0].z) == (473977419, 85455938, -10)
    assert math.isnan(items[0].param4)
    assert (items[1].frame, items[1].x, items[1].y, items[1].autocontinue) == (1, 35000, 40000, 0)


def test_plan_round_trip_and_write_by_suffix(tmp_path):
    items = parse_plan(json.dumps(PLAN)).items
    plan_path = tmp_path / "out.plan"
    write_mission(plan_path, items)
    doc = json.loads(plan_path.read_text())
    assert doc["fileType"] == "Plan" and doc["mission"]["items"][0]["params"][3] is None
    assert doc["mission"]["plannedHomePosition"][:2] == [47.3977419, 8.5455938]
    assert all(same(a, b) for a, b in zip(read_mission(plan_path).items, items, strict=True))
    wpl_path = tmp_path / "out.waypoints"
    write_mission(wpl_path, items)
    assert wpl_path.read_text().startswith("QGC WPL 110\n")
    assert all(same(a, b) for a, b in zip(read_mission(wpl_path).items, items, strict=True))
    again = parse_plan(format_plan(items)).items
    assert all(same(a, b) for a, b in zip(again, items, strict=True))


def test_complex_items_are_refused_clearly():
    plan = json.loads(json.dumps(PLAN))
    plan["mission"]["items"].insert(1, {"type": "ComplexItem", "complexItemType": "survey"})
    with pytest.raises(
        UserError, match=r"mission item 1 is a QGroundControl ComplexItem \(survey\)"
    ):
        parse_plan(json.dumps(plan), "survey.plan")


def test_broken_plan_json_names_the_line():
    with pytest.raises(UserError, match=r"^x\.plan:3: not a mission file"):
        parse_plan('{\n "fileType": "Plan",\n "mission": [,]\n}', "x.plan")
    plan = json.loads(json.dumps(PLAN))
    plan["mission"]["items"][0]["params"] = [0, 0, 0]
    with pytest.raises(UserError, match='mission item 0: "params" must be a list of 7'):
        parse_plan(json.dumps(plan), "x.plan")


# --- home and jumps: QGC's .plan conventions, for either vehicle ------------------------------

JUMPING = {
    "fileType": "Plan",
    "mission": {
        "plannedHomePosition": [36.7, -122.1, 12.0],
        "items": [
            {
                "type": "SimpleItem",
                "command": 16,
                "doJumpId": 3,
                "frame": 1,
                "params": [0, 0.5, 0, None, 6.0, 0.0, 2.0],
            },
            {
                "type": "SimpleItem",
                "command": 19,
                "doJumpId": 4,
                "frame": 1,
                "params": [5, 0, 0, 0, 6.0, 6.0, 2.0],
            },
            {
                "type": "SimpleItem",
                "command": 177,
                "doJumpId": 5,
                "frame": 2,
                "params": [3, 2, 0, 0, 0, 0, 0],
            },
        ],
    },
}


def no_vehicle_home():
    raise AssertionError("the planned home was there: the vehicle's is not needed")


def test_a_plan_for_an_ardupilot_vehicle_gets_home_in_item_0_and_jumps_to_seqs():
    mission = parse_plan(json.dumps(JUMPING))
    assert mission.home == (36.7, -122.1, 12.0) and mission.jump_ids == (3, 4, 5)
    items = mission.for_vehicle(True, no_vehicle_home)
    assert [i.seq for i in items] == [0, 1, 2, 3]
    home = items[0]
    assert (home.command, home.frame) == (WP, mavlink.MAV_FRAME_GLOBAL)
    assert (home.x, home.y, home.z) == (367000000, -1221000000, 12.0)
    assert items[3].param1 == 1 and items[3].param2 == 2  # doJumpId 3 is seq 1; repeats kept
    assert items[1].x == 60000 and items[2].command == 19


def test_a_plan_for_a_generic_vehicle_starts_at_0_and_needs_no_home():
    items = parse_plan(json.dumps(JUMPING)).for_vehicle(False, no_vehicle_home)
    assert [i.seq for i in items] == [0, 1, 2] and items[2].param1 == 0


def test_without_a_planned_home_the_vehicles_is_used():
    plan = json.loads(json.dumps(JUMPING))
    del plan["mission"]["plannedHomePosition"]
    items = parse_plan(json.dumps(plan)).for_vehicle(True, lambda: (1.5, 2.5, -3.0))
    assert (items[0].x, items[0].y, items[0].z) == (15000000, 25000000, -3.0)


def test_a_wpl_is_sent_as_it_is():
    mission = MissionFile(tuple(parse_wpl(WPL_TEXT)))
    assert mission.for_vehicle(True, no_vehicle_home) == list(mission.items)
    assert mission.for_vehicle(False, no_vehicle_home) == list(mission.items)


def test_a_generated_mission_is_sent_after_home_to_an_ardupilot_vehicle():
    items = parse_wpl(WPL_TEXT)
    sent = MissionFile.after_home(items).for_vehicle(True, lambda: (1.0, 2.0, 0.0))
    assert len(sent) == 4 and sent[0].x == 10000000 and [i.seq for i in sent] == [0, 1, 2, 3]
    assert all(same(a, replace(b, seq=b.seq + 1)) for a, b in zip(sent[1:], items, strict=True))


@pytest.mark.parametrize(
    ("change", "what"),
    [
        (lambda p: p["mission"]["items"][2]["params"].__setitem__(0, 9), "doJumpId 9"),
        (lambda p: p["mission"]["items"][2]["params"].__setitem__(0, None), "doJumpId nan"),
        (lambda p: p["mission"]["items"][1].__setitem__("doJumpId", 3), "item 0's too"),
        (lambda p: p["mission"]["items"][1].__setitem__("doJumpId", 0), "doJumpId"),
        (lambda p: p["mission"].__setitem__("plannedHomePosition", [95, 0, 0]), "latitude"),
        (lambda p: p["mission"].__setitem__("plannedHomePosition", [1, 2]), "altitude"),
    ],
)
def test_bad_jumps_and_homes_in_a_plan_are_named(change, what):
    plan = json.loads(json.dumps(JUMPING))
    change(plan)
    with pytest.raises(UserError) as err:
        parse_plan(json.dumps(plan), "survey.plan")
    assert str(err.value).startswith("survey.plan: ") and what in str(err.value)


def test_a_download_from_an_ardupilot_vehicle_is_written_with_its_home_planned():
    sent = parse_plan(json.dumps(JUMPING)).for_vehicle(True, no_vehicle_home)
    doc = json.loads(format_plan(sent, home_first=True))
    mission = doc["mission"]
    assert mission["plannedHomePosition"] == [36.7, -122.1, 12.0]
    assert [i["doJumpId"] for i in mission["items"]] == [1, 2, 3]
    assert mission["items"][2]["params"][0] == 1  # seq 1 is doJumpId 1
    again = parse_plan(json.dumps(doc)).for_vehicle(True, no_vehicle_home)
    assert all(same(a, b) for a, b in zip(again, sent, strict=True))
