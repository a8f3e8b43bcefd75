"""Mission items as the vehicle understands them, and the checks that turn raw items into them.

The mission protocol layer hands over ``RawMissionItem`` records exactly as MAVLink carried
them; ``interpret`` converts every frame to local NED metres about the geodetic origin and
refuses, with the MAV_MISSION_* code a ground station can show, anything the vehicle cannot
fly. A refused upload raises before anything is built, so the mission in force stays as it was.

Item 0. Under ArduPilot's convention (``home_item=True``, the ArduPilot identity) item 0 is
home: ground stations for ArduPilot (QGroundControl, Mission Planner) send it in row 0 and
AP_Mission stores it but never flies it, and answers a download of item 0 with the vehicle's
own home (AP_Mission::read_cmd_from_storage). It is checked only as ArduPilot checks it (its
coordinates are numbers, latitude and longitude in range), not as a place to go: QGC's planned
home often has a land altitude. Under the generic convention item 0 is the first real item.
Either way an item's ``seq`` is its MAVLink sequence number, the only number that crosses a
boundary (MISSION_CURRENT, MISSION_ITEM_REACHED, DO_JUMP targets, the status topic).

What this vehicle does with each command, read from ArduSub (commands_logic.cpp,
mode_auto.cpp) and ArduPilot's AP_Mission:
- flown: NAV_WAYPOINT, NAV_LOITER_UNLIM, NAV_LOITER_TIME, NAV_LOITER_TURNS (this vehicle's
  helix), NAV_RETURN_TO_LAUNCH, NAV_LAND (ArduSub surfaces), NAV_DELAY, CONDITION_DELAY,
  CONDITION_YAW, DO_CHANGE_SPEED, DO_JUMP, DO_SET_HOME;
- accepted and skipped with a STATUSTEXT when reached (``SKIPPED``): commands AP_Mission
  stores that ArduSub's start_command does not fly (takeoff, VTOL, fixed-wing items, DO_SET_MODE
  and the like, "Skipping invalid cmd" in ArduSub) and outputs this vehicle has not (servos,
  relays, cameras, gripper): a plan written for a BlueROV2 flies, and says what it left out;
- refused at upload with MAV_MISSION_UNSUPPORTED (``REFUSED``): commands ArduSub flies that
  this vehicle cannot, so that none is flown as something else (splines, ROI, camera mount,
  an external navigator), and every command AP_Mission does not know (ArduPilot refuses those
  the same way).

A position whose latitude and longitude are both 0 in a global frame means "where the vehicle
is when the item starts", as ArduSub reads it (do_nav_wp, do_loiter_unlimited, do_circle,
do_surface); it is kept as NaN x, y here. Altitude 0 is the surface, not ArduSub's "current
altitude": the interface fixes z as an altitude, negative below the surface.

Speed is always the speed along the path, in three dimensions: on a straight leg it is the
speed along the segment, on a helix the speed along the helix (horizontal and vertical motion
together).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from auvlink.geo import GeoOrigin, wrap_angle
from auvlink.mavlink.mission_items import GLOBAL_FRAMES, command_name, frame_name, xy_scale
from auvlink.records import RawMissionItem

if TYPE_CHECKING:
    from auvlink.vehicle import VehicleParams  # the type only: loading a vehicle is I/O

Vec3 = tuple[float, float, float]

FLOWN_GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    }
)
SUPPORTED_FRAMES = FLOWN_GLOBAL_FRAMES | {mavlink.MAV_FRAME_LOCAL_NED}

# MAVLink's DO_CHANGE_SPEED conventions for param2.
SPEED_NO_CHANGE = -1.0
SPEED_DEFAULT = -2.0

REPEAT_FOREVER = -1
"""DO_JUMP param2 that repeats without end (AP_MISSION_JUMP_REPEAT_FOREVER)."""
MAX_REPEAT = 32767
"""The largest DO_JUMP repeat count: AP_Mission keeps it in an int16."""

HOME_SEQ = 0
"""Under ArduPilot's convention the seq of home, which is not flown."""

_PARAM_ERRORS = {
    1: mavlink.MAV_MISSION_INVALID_PARAM1,
    2: mavlink.MAV_MISSION_INVALID_PARAM2,
    3: mavlink.MAV_MISSION_INVALID_PARAM3,
    4: mavlink.MAV_MISSION_INVALID_PARAM4,
}

_C = mavlink
SKIPPED: dict[int, str] = {
    **dict.fromkeys(
        (
            _C.MAV_CMD_NAV_TAKEOFF,
            _C.MAV_CMD_NAV_CONTINUE_AND_CHANGE_ALT,
            _C.MAV_CMD_NAV_LOITER_TO_ALT,
            _C.MAV_CMD_NAV_VTOL_TAKEOFF,
            _C.MAV_CMD_NAV_VTOL_LAND,
            _C.MAV_CMD_NAV_PAYLOAD_PLACE,
            _C.MAV_CMD_NAV_SET_YAW_SPEED,
            _C.MAV_CMD_DO_SET_MODE,
            _C.MAV_CMD_DO_LAND_START,
            _C.MAV_CMD_DO_GO_AROUND,
            _C.MAV_CMD_DO_FENCE_ENABLE,
            _C.MAV_CMD_DO_INVERTED_FLIGHT,
            _C.MAV_CMD_DO_AUTOTUNE_ENABLE,
            _C.MAV_CMD_DO_VTOL_TRANSITION,
            _C.MAV_CMD_DO_SET_REVERSE,
            _C.MAV_CMD_DO_ENGINE_CONTROL,
            _C.MAV_CMD_DO_PARACHUTE,
        ),
        "ArduSub does not fly it",
    ),
    **dict.fromkeys(
        (
            _C.MAV_CMD_DO_SET_SERVO,
            _C.MAV_CMD_DO_REPEAT_SERVO,
            _C.MAV_CMD_DO_SET_RELAY,
            _C.MAV_CMD_DO_REPEAT_RELAY,
            _C.MAV_CMD_DO_DIGICAM_CONFIGURE,
            _C.MAV_CMD_DO_DIGICAM_CONTROL,
            _C.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
            _C.MAV_CMD_DO_CONTROL_VIDEO,
            _C.MAV_CMD_DO_GRIPPER,
            _C.MAV_CMD_DO_WINCH,
        ),
        "this vehicle has no servo, relay, camera, gripper or winch outputs",
    ),
}
"""Commands stored and skipped when reached (AP_Mission stores them; ArduSub skips them, or
this vehicle has nothing to drive), with the reason the STATUSTEXT gives."""

REFUSED: dict[int, str] = {
    _C.MAV_CMD_NAV_SPLINE_WAYPOINT: "this vehicle flies straight legs only: use NAV_WAYPOINT",
    _C.MAV_CMD_NAV_GUIDED_ENABLE: "this vehicle takes no external navigator in a mission",
    _C.MAV_CMD_DO_GUIDED_LIMITS: "this vehicle takes no external navigator in a mission",
    _C.MAV_CMD_CONDITION_DISTANCE: "not flown by this vehicle: use NAV_WAYPOINT legs",
    _C.MAV_CMD_DO_SET_ROI: "this vehicle has no camera mount: set the heading by CONDITION_YAW",
    _C.MAV_CMD_DO_MOUNT_CONTROL: "this vehicle has no camera mount",
}
"""Commands ArduSub flies that this vehicle cannot: refused at upload, never flown as
something else."""


class MissionError(ValueError):
    """An item the vehicle cannot fly: the MAV_MISSION_* code for MISSION_ACK and its seq."""

    def __init__(self, code: int, seq: int, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.seq = seq
        self.message = message

    @property
    def code_name(self) -> str:
        entry = mavlink.enums["MAV_MISSION_RESULT"].get(self.code)
        return entry.name if entry is not None else str(self.code)


@dataclass(frozen=True)
class MissionLimits:
    """What a mission may ask of the vehicle, and the defaults guidance flies with.

    Speeds are along the path (m/s), with their acceleration (m/s^2) and jerk (m/s^3); yaw
    rate, acceleration and jerk in rad/s, rad/s^2 and rad/s^3.
    ``acceptance_radius`` serves waypoints whose param2 is 0 (the MAVLink "use the default")
    and the end of a helix. ``max_range`` keeps items within the flat-earth conversion's reach.
    """

    max_depth: float = 1200.0
    max_speed: float = 1.2
    cruise_speed: float = 0.5
    acceleration: float = 0.2
    jerk: float = 0.2
    yaw_rate: float = 0.3
    yaw_acceleration: float = 0.2
    yaw_jerk: float = 0.3
    acceptance_radius: float = 1.0
    max_range: float = 50_000.0

    def __post_init__(self) -> None:
        for name in (
            "max_depth",
            "max_speed",
            "cruise_speed",
            "acceleration",
            "jerk",
            "yaw_rate",
            "yaw_acceleration",
            "yaw_jerk",
            "acceptance_radius",
            "max_range",
        ):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"mission limit {name} must be positive, got {value!r}")
        if self.cruise_speed > self.max_speed:
            raise ValueError(
                f"cruise_speed {self.cruise_speed:g} m/s exceeds max_speed {self.max_speed:g} m/s"
            )

    @classmethod
    def for_vehicle(cls, vehicle: VehicleParams, **overrides: float) -> MissionLimits:
        """Limits with the vehicle file's maximum depth; other fields default or overridden."""
        return cls(**{"max_depth": vehicle.max_depth, **overrides})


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


def interpret(
    items: list[RawMissionItem],
    origin: GeoOrigin,
    limits: MissionLimits,
    home_item: bool = False,
) -> Mission:
    """Check and convert raw items; raise MissionError at the first one the vehicle cannot fly.

    With ``home_item`` item 0 is home (ArduPilot's convention): checked, not flown.
    """
    for index, raw in enumerate(items):
        if raw.seq != index:
            raise MissionError(
                mavlink.MAV_MISSION_INVALID_SEQUENCE,
                raw.seq,
                f"item at position {index} has seq {raw.seq}: items must be numbered 0..n-1",
            )
    first = 1 if home_item else 0
    if home_item and items:
        _check_home(_ItemReader(items[0], origin, limits))
    parsed = tuple(_parse(_ItemReader(raw, origin, limits)) for raw in items[first:])
    mission = Mission(parsed, first if items else 0)
    _check_jumps(mission)
    return mission


def _parse(r: _ItemReader) -> MissionItem:
    command = r.raw.command
    parser = _PARSERS.get(command)
    if parser is not None:
        return parser(r)
    if command in SKIPPED:
        return Skipped(r.raw.seq, command, is_nav_command(command), SKIPPED[command])
    why = REFUSED.get(command)
    if why is None:
        flown = ", ".join(command_name(c) for c in _PARSERS)
        why = f"command is not supported (flown: {flown})"
    raise MissionError(mavlink.MAV_MISSION_UNSUPPORTED, r.raw.seq, f"{r.where}: {why}")


def _check_home(r: _ItemReader) -> None:
    """Item 0 under ArduPilot's convention: numbers, and a latitude/longitude in range."""
    for n, name in ((5, "x"), (6, "y")):
        r.coordinate(n, name)
    if not math.isfinite(float(r.raw.z)):
        raise r.fail(mavlink.MAV_MISSION_INVALID_PARAM7, "z", f"must be a number, got {r.raw.z}")
    if r.raw.frame in GLOBAL_FRAMES:
        r.latlon()


def _check_jumps(mission: Mission) -> None:
    """Every DO_JUMP names a flown item other than itself, and a jump repeated forever has a
    navigation item in its loop: else the vehicle would spin through items without flying.

    ArduPilot refuses a target of 0 (home) or beyond the mission at upload (MAV_MISSION_ERROR
    in MissionItemProtocol_Waypoints); a jump to itself it accepts, then ends the mission there
    without a word (AP_Mission::get_next_cmd gives up after 64 jumps). Here both are refused,
    with the parameter's own code, so the mission in force stays and the operator is told.
    """
    for index, item in enumerate(mission.items):
        if not isinstance(item, Jump):
            continue
        where = f"item {item.seq} (DO_JUMP)"
        target = mission.index_of(item.target)
        if target is None:
            what = (
                "item 0, which is home and is not flown"
                if mission.first_seq and item.target == HOME_SEQ
                else f"item {item.target}, which the mission does not have"
            )
            raise MissionError(
                mavlink.MAV_MISSION_INVALID_PARAM1,
                item.seq,
                f"{where}: param1 (target) jumps to {what}",
            )
        if target == index:
            raise MissionError(
                mavlink.MAV_MISSION_INVALID_PARAM1,
                item.seq,
                f"{where}: param1 (target) jumps to itself, a loop that flies nothing",
            )
        loop = mission.items[target:index]
        if item.repeat == REPEAT_FOREVER and target < index and not any(map(is_nav, loop)):
            raise MissionError(
                mavlink.MAV_MISSION_INVALID_PARAM1,
                item.seq,
                f"{where}: param1 (target) repeats forever a loop with no navigation item",
            )


class _ItemReader:
    """Reads one raw item's fields, raising a MissionError that names the item and field."""

    def __init__(self, raw: RawMissionItem, origin: GeoOrigin, limits: MissionLimits) -> None:
        self.raw = raw
        self.origin = origin
        self.limits = limits
        self.where = f"item {raw.seq} ({command_name(raw.command)})"

    def fail(self, code: int, field: str, problem: str) -> MissionError:
        return MissionError(code, self.raw.seq, f"{self.where}: {field} {problem}")

    def param(self, n: int, name: str, allow_nan: bool = False) -> float:
        value = float(getattr(self.raw, f"param{n}"))
        if math.isnan(value) and allow_nan:
            return value
        if not math.isfinite(value):
            raise self.fail(
                _PARAM_ERRORS[n], f"param{n} ({name})", f"must be a number, got {value}"
            )
        return value

    def whole(self, n: int, name: str, low: int, high: int) -> int:
        """A parameter that must be a whole number within [low, high]."""
        value = self.param(n, name)
        if value != int(value) or not low <= value <= high:
            raise self.param_error(
                n, name, f"must be a whole number from {low} to {high}, got {value:g}"
            )
        return int(value)

    def param_error(self, n: int, name: str, problem: str) -> MissionError:
        return self.fail(_PARAM_ERRORS[n], f"param{n} ({name})", problem)

    def seconds(self, n: int, name: str) -> float:
        """A time in seconds: a number, not negative."""
        value = self.param(n, name)
        if value < 0.0:
            raise self.param_error(n, name, f"must be >= 0 s, got {value:g}")
        return value

    def position(self, here_allowed: bool = False) -> Vec3:
        """The item's x, y, z as local NED metres, checked against depth and range limits.

        With ``here_allowed``, latitude = longitude = 0 in a global frame is ArduSub's "where
        the vehicle is": NaN x, y.
        """
        raw, limits = self.raw, self.limits
        if raw.frame not in SUPPORTED_FRAMES:
            raise MissionError(
                mavlink.MAV_MISSION_UNSUPPORTED_FRAME,
                raw.seq,
                f"{self.where}: frame {frame_name(raw.frame)} is not supported "
                "(use LOCAL_NED, GLOBAL or GLOBAL_RELATIVE_ALT, or their _INT forms)",
            )
        x_field, y_field = self.coordinate(5, "x"), self.coordinate(6, "y")
        z = float(raw.z)
        if not math.isfinite(z):
            raise self.fail(mavlink.MAV_MISSION_INVALID_PARAM7, "z", f"must be a number, got {z}")
        if raw.frame in FLOWN_GLOBAL_FRAMES:
            here = here_allowed and x_field == 0.0 and y_field == 0.0
            lat, lon = self.latlon()
            x, y, depth = self.origin.to_local(lat, lon, z)
            if here:
                x, y = math.nan, math.nan
            where_z = "z (altitude, negative below the surface)"
        else:
            scale = xy_scale(raw.frame) if raw.is_int else 1.0
            x, y, depth = x_field / scale, y_field / scale, z
            where_z = "z (depth)"
        for value, code, name in (
            (x, mavlink.MAV_MISSION_INVALID_PARAM5_X, "x (north)"),
            (y, mavlink.MAV_MISSION_INVALID_PARAM6_Y, "y (east)"),
        ):
            if abs(value) > limits.max_range:
                raise self.fail(
                    code,
                    name,
                    f"is {value:.0f} m from the origin, beyond the {limits.max_range:g} m range",
                )
        if depth < 0.0:
            raise self.fail(
                mavlink.MAV_MISSION_INVALID_PARAM7,
                where_z,
                f"puts the vehicle {-depth:g} m above the surface",
            )
        if depth > limits.max_depth:
            raise self.fail(
                mavlink.MAV_MISSION_INVALID_PARAM7,
                where_z,
                f"asks for {depth:g} m depth, beyond the vehicle's {limits.max_depth:g} m",
            )
        return (x, y, depth)

    def latlon(self) -> tuple[float, float]:
        """Latitude and longitude (degrees) of a global-frame item, checked to be in range."""
        raw = self.raw
        scale = xy_scale(raw.frame) if raw.is_int else 1.0
        lat, lon = self.coordinate(5, "x") / scale, self.coordinate(6, "y") / scale
        if abs(lat) > 90.0:
            raise self.fail(
                mavlink.MAV_MISSION_INVALID_PARAM5_X, "x (latitude)", f"{lat} is not in +-90"
            )
        if abs(lon) > 180.0:
            raise self.fail(
                mavlink.MAV_MISSION_INVALID_PARAM6_Y, "y (longitude)", f"{lon} is not in +-180"
            )
        return lat, lon

    def coordinate(self, n: int, name: str) -> float:
        value = float(getattr(self.raw, name))
        if not math.isfinite(value):
            code = (
                mavlink.MAV_MISSION_INVALID_PARAM5_X
                if n == 5
                else mavlink.MAV_MISSION_INVALID_PARAM6_Y
            )
            raise self.fail(code, name, f"must be a number, got {value}")
        return value


def _waypoint(r: _ItemReader) -> Waypoint:
    position = r.position(here_allowed=True)
    hold = r.param(1, "hold time")
    if hold < 0.0:
        raise r.param_error(1, "hold time", f"must be >= 0 s, got {hold:g}")
    radius = r.param(2, "acceptance radius")
    if radius < 0.0:
        raise r.param_error(2, "acceptance radius", f"must be > 0 m (0 = default), got {radius:g}")
    yaw = r.param(4, "yaw", allow_nan=True)
    return Waypoint(
        r.raw.seq,
        position,
        hold,
        radius if radius > 0.0 else r.limits.acceptance_radius,
        math.nan if math.isnan(yaw) else wrap_angle(math.radians(yaw)),
    )


def _loiter_unlimited(r: _ItemReader) -> Loiter:
    return Loiter(r.raw.seq, r.position(here_allowed=True), None)


def _loiter_time(r: _ItemReader) -> Loiter:
    duration = r.seconds(1, "loiter time")
    return Loiter(r.raw.seq, r.position(here_allowed=True), duration)


def _loiter_turns(r: _ItemReader) -> LoiterTurns:
    x, y, end_depth = r.position(here_allowed=True)
    turns = r.param(1, "turns")
    if turns <= 0.0:
        raise r.param_error(1, "turns", f"must be > 0, got {turns:g}")
    radius = r.param(3, "radius")
    if radius == 0.0:
        raise r.param_error(
            3, "radius", "must not be 0 m (positive: clockwise, negative: counter-clockwise)"
        )
    if abs(radius) > r.limits.max_range:
        raise r.param_error(
            3, "radius", f"{radius:g} m is beyond the {r.limits.max_range:g} m range"
        )
    return LoiterTurns(r.raw.seq, (x, y), turns, radius, end_depth)


def _return_to_launch(r: _ItemReader) -> ReturnToLaunch:
    return ReturnToLaunch(r.raw.seq)


def _land(r: _ItemReader) -> Land:
    x, y, _ = r.position(here_allowed=True)  # z checked as ArduSub does, not used
    return Land(r.raw.seq, (x, y))


def _nav_delay(r: _ItemReader) -> NavDelay:
    seconds = r.param(1, "delay")
    if seconds == -1.0:
        raise r.param_error(
            1, "delay", "-1 asks for a time of day (params 2-4), and the vehicle has no UTC clock"
        )
    if seconds < 0.0:
        raise r.param_error(1, "delay", f"must be >= 0 s, got {seconds:g}")
    return NavDelay(r.raw.seq, seconds)


def _condition_delay(r: _ItemReader) -> ConditionDelay:
    return ConditionDelay(r.raw.seq, r.seconds(1, "delay"))


def _change_speed(r: _ItemReader) -> ChangeSpeed:
    speed = r.param(2, "speed")
    if speed == SPEED_NO_CHANGE:
        return ChangeSpeed(r.raw.seq, None)
    if speed == SPEED_DEFAULT:
        return ChangeSpeed(r.raw.seq, r.limits.cruise_speed)
    if speed <= 0.0:
        raise r.param_error(2, "speed", f"must be > 0 m/s (or -1: no change), got {speed:g}")
    if speed > r.limits.max_speed:
        raise r.param_error(
            2, "speed", f"{speed:g} m/s exceeds the vehicle's {r.limits.max_speed:g} m/s"
        )
    return ChangeSpeed(r.raw.seq, speed)


def _condition_yaw(r: _ItemReader) -> ConditionYaw:
    angle = r.param(1, "heading")
    rate = r.param(2, "rate")
    if rate < 0.0:
        raise r.param_error(2, "rate", f"must be >= 0 deg/s (0 = default), got {rate:g}")
    direction = r.param(3, "direction")
    relative = r.param(4, "relative", allow_nan=True)
    if not (math.isnan(relative) or relative in (0.0, 1.0)):
        raise r.param_error(
            4, "relative", f"must be 0 (absolute) or 1 (relative), got {relative:g}"
        )
    rate_rad = math.radians(rate) if rate > 0.0 else None
    if relative == 1.0:
        turn = -angle if direction < 0.0 else angle
        return ConditionYaw(r.raw.seq, math.radians(turn), relative=True, rate=rate_rad)
    return ConditionYaw(r.raw.seq, wrap_angle(math.radians(angle)), rate=rate_rad)


def _jump(r: _ItemReader) -> Jump:
    target = r.whole(1, "target", 0, 65535)
    repeat = r.whole(2, "repeat", REPEAT_FOREVER, MAX_REPEAT)
    return Jump(r.raw.seq, target, repeat)


def _set_home(r: _ItemReader) -> SetHome:
    use_current = r.param(1, "use current")
    if use_current not in (0.0, 1.0):
        raise r.param_error(
            1, "use current", f"must be 1 (where the vehicle is) or 0 (x, y, z): {use_current:g}"
        )
    raw = r.raw
    no_location = raw.x == 0 and raw.y == 0 and raw.z == 0 and raw.frame in GLOBAL_FRAMES
    if use_current == 1.0 or no_location:  # ArduSub's do_set_home: either means "here"
        return SetHome(raw.seq, None)
    return SetHome(raw.seq, r.position())


_PARSERS: dict[int, Callable[[_ItemReader], MissionItem]] = {
    mavlink.MAV_CMD_NAV_WAYPOINT: _waypoint,
    mavlink.MAV_CMD_NAV_LOITER_UNLIM: _loiter_unlimited,
    mavlink.MAV_CMD_NAV_LOITER_TIME: _loiter_time,
    mavlink.MAV_CMD_NAV_LOITER_TURNS: _loiter_turns,
    mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH: _return_to_launch,
    mavlink.MAV_CMD_NAV_LAND: _land,
    mavlink.MAV_CMD_NAV_DELAY: _nav_delay,
    mavlink.MAV_CMD_CONDITION_DELAY: _condition_delay,
    mavlink.MAV_CMD_CONDITION_YAW: _condition_yaw,
    mavlink.MAV_CMD_DO_CHANGE_SPEED: _change_speed,
    mavlink.MAV_CMD_DO_JUMP: _jump,
    mavlink.MAV_CMD_DO_SET_HOME: _set_home,
}
