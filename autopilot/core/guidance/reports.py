"""What guidance tells the commander: reports of items started, reached, and the end."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from autopilot.core.geometry import Vec3


class ReportKind(Enum):
    """What happened; the autopilot maps each to a MAVLink message."""

    ITEM_STARTED = "item_started"  # MISSION_CURRENT(seq): a navigation item began
    ITEM_REACHED = "item_reached"  # MISSION_ITEM_REACHED(seq): an item is done (ArduSub's)
    MISSION_FINISHED = "mission_finished"  # STATUSTEXT, MISSION_CURRENT state complete
    HOME_SET = "home_set"  # HOME_POSITION and STATUSTEXT: DO_SET_HOME moved home
    NOTICE = "notice"  # STATUSTEXT (info): a jump counted, a helix slowed down by its radius
    WARNING = "warning"  # STATUSTEXT (warning): an item skipped or cut short


@dataclass(frozen=True)
class MissionReport:
    """Something the ground station should hear of, at simulation time ``t``; ``position`` is
    the new home of a HOME_SET (NED m)."""

    t: float
    kind: ReportKind
    seq: int
    text: str
    position: Vec3 | None = None


@dataclass(frozen=True)
class ReachedItem:
    """An item done, and when."""

    seq: int
    t: float


@dataclass(frozen=True)
class MissionProgress:
    """Where the mission stands: the current navigation item's seq (-1 for an empty mission)."""

    current_seq: int
    reached: tuple[ReachedItem, ...]
    finished: bool
