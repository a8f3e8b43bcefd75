"""Missions the tests fly or upload, and the MCAP logs of flights read back by topic."""

from __future__ import annotations

import json
import math

from mcap.reader import make_reader
from pymavlink import mavutil

from auvlink.records import RawMissionItem

M = mavutil.mavlink
HELIX_SEQ = 4
"""The helix's item in ``survey_with_helix``."""


def plan(path, items):
    """A QGroundControl .plan file of simple items (command, frame, params[7])."""
    doc = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "test",
        "mission": {
            "items": [
                {
                    "type": "SimpleItem",
                    "command": c,
                    "frame": f,
                    "params": p,
                    "autoContinue": True,
                    "doJumpId": i + 1,
                }
                for i, (c, f, p) in enumerate(items)
            ]
        },
    }
    path.write_text(json.dumps(doc))


def survey_with_helix(path):
    """Two waypoints, a speed change, a heading and a one-turn helix, as a .plan file."""
    local, nan = M.MAV_FRAME_LOCAL_NED, None
    plan(
        path,
        [
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.3, 0, nan, 6.0, 0.0, 2.0]),
            (M.MAV_CMD_NAV_WAYPOINT, local, [0, 0.3, 0, nan, 6.0, 6.0, 3.0]),
            (M.MAV_CMD_DO_CHANGE_SPEED, local, [1, 0.4, -1, 0, 0, 0, 0]),
            (M.MAV_CMD_CONDITION_YAW, local, [30, 0, 0, 0, 0, 0, 0]),
            (M.MAV_CMD_NAV_LOITER_TURNS, local, [1, 0, 3.0, 0, 6.0, 9.0, 5.0]),
        ],
    )


def read_topics(path) -> dict[str, list[dict]]:
    """An MCAP log as topic (the key without ``auv/<sysid>/``) -> its records, decoded."""
    topics: dict[str, list[dict]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topic = channel.topic.split("/", 2)[2]
            topics.setdefault(topic, []).append(json.loads(message.data))
    return topics


def topic_counts(path) -> dict[str, int]:
    """Messages per topic (the key without ``auv/<sysid>/``) of an MCAP log."""
    return {topic: len(rows) for topic, rows in read_topics(path).items()}


def by_time(rows, *fields):
    """Records keyed by their simulation time (to the millisecond): the fields asked for."""
    return {round(r["t"], 3): tuple(r[f] for f in fields) for r in rows}


def waypoints(n: int, frame: int = M.MAV_FRAME_LOCAL_NED) -> list[RawMissionItem]:
    """``n`` local waypoints 5 m apart northwards, one metre deeper each."""
    return [
        RawMissionItem(i, frame, M.MAV_CMD_NAV_WAYPOINT, 0, 1, 0, math.nan, i * 50000, -i, 3)
        for i in range(n)
    ]


def same_items(a, b) -> bool:
    """Two lists of mission items equal field by field, NaN equal to NaN."""

    def key(it):
        return tuple(
            "nan" if isinstance(v, float) and math.isnan(v) else v for v in vars(it).values()
        )

    return [key(x) for x in a] == [key(x) for x in b]
