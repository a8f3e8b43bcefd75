"""The mission items as the vehicle flies them, and the interpreted mission that holds them.

Positions are local NED metres about the geodetic origin; a NaN x, y is "where the vehicle is
when the item starts" (see the package docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.geometry import Vec3

REPEAT_FOREVER = -1
"""DO_JUMP param2 that repeats without end (AP_MISSION_JUMP_REPEAT_FOREVER)."""
MAX_REPEAT = 32767
"""The largest DO_JUMP repeat count: AP_Mission keeps it in an int16."""

HOME_SEQ = 0
"""Under ArduPilot's convention the seq of home, which is not flown."""


# --- navigation items: each is flown until it is done, one at a time ------------------------


@dataclass(frozen=True)
class Waypoint:
    """Go to ``position`` (NED m), then hold ``hold`` s once inside ``acceptance_radius`` m.

    ``yaw`` (rad) sets an absolute heading that stays in force; NaN keeps the heading mode.
    A NaN x, y is where the vehicle is when the item starts.
    """

    seq: int
    position: Vec3
    hold: float
    acceptance_radius: float
    yaw: float = math.nan


@dataclass(frozen=True)
class Loiter:
    """Go to ``position`` and keep station there: for ``duration`` s once reached (LOITER_TIME),
    or until the mission is moved on (LOITER_UNLIM: ``duration`` is None, never done).

    A fully actuated vehicle loiters by holding the point, as ArduSub does (param3's circle is
    for aircraft that must keep moving). A NaN x, y is where the vehicle is when it starts.
    """

    seq: int
    position: Vec3
    duration: float | None


@dataclass(frozen=True)
class LoiterTurns:
    """A helix about ``centre`` (x, y): ``turns`` turns, clockwise seen from above if radius > 0.

    It starts at the vehicle's bearing from the centre and its depth when the item begins and
    reaches ``end_depth`` linearly over the turns. A NaN centre is where the vehicle is.
    """

    seq: int
    centre: tuple[float, float]
    turns: float
    radius: float
    end_depth: float

    @property
    def clockwise(self) -> bool:
        return self.radius > 0.0


@dataclass(frozen=True)
class ReturnToLaunch:
    """Go straight to home (its depth too), as ArduSub's do_RTL flies to ahrs home; then the
    mission goes on with the next item."""

    seq: int


@dataclass(frozen=True)
class Land:
    """Surface, as ArduSub's do_surface: at ``position`` (x, y; NaN: where the vehicle is),
    reached at the current depth first, then straight up to the surface."""

    seq: int
    position: tuple[float, float]


@dataclass(frozen=True)
class NavDelay:
    """Hold where the last item left the vehicle for ``seconds`` before the next navigation
    item (ArduSub's do_nav_delay keeps the previous target)."""

    seq: int
    seconds: float


@dataclass(frozen=True)
class Skipped:
    """A command this vehicle stores but does not fly (``SKIPPED``): said when reached."""

    seq: int
    command: int
    nav: bool
    reason: str


# --- conditions and actions: run alongside the navigation item after them ------------------


@dataclass(frozen=True)
class ChangeSpeed:
    """Speed along the path (m/s) from here on; None keeps the speed in force (MAVLink's -1)."""

    seq: int
    speed: float | None


@dataclass(frozen=True)
class ConditionYaw:
    """A heading held until another item changes it; done once it is reached.

    ``heading`` is absolute (rad, wrapped to (-pi, pi]) or, if ``relative``, the signed turn
    from the heading being tracked when the item starts (param3 < 0 turns it the other way, as
    in ArduSub's set_auto_yaw_look_at_heading). ``rate`` (rad/s) slows the turn; None is the
    vehicle's default. Turns take the short way round, as ArduSub's heading controller does.
    """

    seq: int
    heading: float
    relative: bool = False
    rate: float | None = None


@dataclass(frozen=True)
class ConditionDelay:
    """Hold back the DO and CONDITION items after this one for ``seconds``; the navigation
    item after them flies meanwhile (AP_Mission's do-command queue)."""

    seq: int
    seconds: float


@dataclass(frozen=True)
class Jump:
    """Go on at item ``target`` (a seq), ``repeat`` times (REPEAT_FOREVER: always); after
    that, with the item after the jump (AP_Mission::get_next_cmd)."""

    seq: int
    target: int
    repeat: int


@dataclass(frozen=True)
class SetHome:
    """Make ``position`` home (None: where the vehicle is); RTL then returns there."""

    seq: int
    position: Vec3 | None


NavItem = Waypoint | Loiter | LoiterTurns | ReturnToLaunch | Land | NavDelay
MissionItem = NavItem | Skipped | ChangeSpeed | ConditionYaw | ConditionDelay | Jump | SetHome

NAV_TYPES = (Waypoint, Loiter, LoiterTurns, ReturnToLaunch, Land, NavDelay)


def is_nav(item: MissionItem) -> bool:
    """A navigation item (AP_Mission::is_nav_cmd): flown one at a time, each until done."""
    return isinstance(item, NAV_TYPES) or (isinstance(item, Skipped) and item.nav)


def is_nav_command(command: int) -> bool:
    """AP_Mission's rule: NAV commands have ids up to MAV_CMD_NAV_LAST, and NAV_SET_YAW_SPEED."""
    return command <= mavlink.MAV_CMD_NAV_LAST or command == mavlink.MAV_CMD_NAV_SET_YAW_SPEED


@dataclass(frozen=True)
class Mission:
    """The interpreted mission: the flown items in order, item i having seq ``first_seq + i``.

    ``first_seq`` is 1 under ArduPilot's convention (item 0 is home) and 0 otherwise.
    """

    items: tuple[MissionItem, ...] = ()
    first_seq: int = 0

    def __len__(self) -> int:
        return len(self.items)

    def index_of(self, seq: int) -> int | None:
        """Position in ``items`` of the item with this seq; None if the mission has none."""
        index = seq - self.first_seq
        return index if 0 <= index < len(self.items) else None

    def start_index(self, seq: int) -> int:
        """Where a start at ``seq`` begins: home (seq 0 under ArduPilot's convention) means
        the first item, as AP_Mission::set_current_cmd(0) restarts at item 1."""
        if self.first_seq and seq == HOME_SEQ:
            return 0
        index = self.index_of(seq)
        if index is None:
            raise ValueError(f"seq {seq} is not an item of this mission")
        return index
