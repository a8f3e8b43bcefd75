"""What a mission in flight keeps between ticks: its legs, its heading plan, the items running."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

from autopilot.core.geometry import Vec3
from autopilot.core.guidance.heading import HeadingPlan
from autopilot.core.guidance.paths import Traverse
from autopilot.core.guidance.reports import ReportKind
from autopilot.core.mission.items import MissionItem
from autopilot.core.mission.limits import MissionLimits
from auvlink.records import NavFix


@dataclass
class NavTarget:
    """The point a navigation item must reach (None: nothing to reach), its hold, and when it
    was reached."""

    pos: Vec3 | None
    radius: float
    hold: float
    reached_at: float | None = None


@dataclass
class RunningItem:
    """An item of the mission being run: its index in the items, when it started, and the
    functions that run it (its family's table entry)."""

    index: int
    item: MissionItem
    since: float
    handler: Any = None
    heading: float = math.nan
    """A CONDITION_YAW's heading, once started."""


@dataclass
class FlightState:
    """The speed and heading mode in force, the legs being flown and the heading plan."""

    speed: float
    absolute_heading: float | None
    traverses: list[Traverse] = field(default_factory=list)
    heading: HeadingPlan | None = None
    nav: NavTarget | None = None


class MissionContext(Protocol):
    """What an item's start and verify functions see of the mission running them (as
    ArduSub's ``do_*``/``verify_*`` see the mission object): its state, limits, home and fix,
    and a way to tell the ground station. The executor is one; the item tables need no more."""

    state: FlightState
    limits: MissionLimits
    home: Vec3
    fix: NavFix | None

    def emit(
        self, t: float, kind: ReportKind, seq: int, text: str, position: Vec3 | None = None
    ) -> None: ...
