"""The per-command parsers: a raw item checked and made the item the vehicle flies.

``interpret`` runs them all and refuses a whole upload at its first bad item, so the mission
in force stays as it was.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.mission.items import (
    HOME_SEQ,
    MAX_REPEAT,
    REPEAT_FOREVER,
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    Jump,
    Land,
    Loiter,
    LoiterTurns,
    Mission,
    MissionItem,
    NavDelay,
    ReturnToLaunch,
    SetHome,
    Skipped,
    Waypoint,
    is_nav,
    is_nav_command,
)
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.mission.reader import ItemReader, MissionError
from auvlink.geo import GeoOrigin, wrap_angle
from auvlink.mavlink.mission_items import GLOBAL_FRAMES, command_name
from auvlink.records import RawMissionItem

# MAVLink's DO_CHANGE_SPEED conventions for param2.
SPEED_NO_CHANGE = -1.0
SPEED_DEFAULT = -2.0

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
        _check_home(ItemReader(items[0], origin, limits))
    parsed = tuple(_parse(ItemReader(raw, origin, limits)) for raw in items[first:])
    if home_item:  # ArduSub ignores NAV_WAYPOINT's param4: WP_YAW_BEHAVIOR turns the vehicle
        parsed = tuple(replace(i, yaw=math.nan) if isinstance(i, Waypoint) else i for i in parsed)
    mission = Mission(parsed, first if items else 0)
    _check_jumps(mission)
    return mission


def _parse(r: ItemReader) -> MissionItem:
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


def _check_home(r: ItemReader) -> None:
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


def _waypoint(r: ItemReader) -> Waypoint:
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


def _loiter_unlimited(r: ItemReader) -> Loiter:
    return Loiter(r.raw.seq, r.position(here_allowed=True), None)


def _loiter_time(r: ItemReader) -> Loiter:
    duration = r.seconds(1, "loiter time")
    return Loiter(r.raw.seq, r.position(here_allowed=True), duration)


def _loiter_turns(r: ItemReader) -> LoiterTurns:
    x, y, end_depth = r.position(here_allowed=True)
    turns = r.param(1, "turns")
    if turns <= 0.0:
        raise r.param_error(1, "turns", f"must be > 0, got {turns:g}")
    radius = r.param(3, "radius")
    if radius == 0.0:
        raise r.param_error(
            3, "radius", "must not be 0 m (positive: clockwise, negative: counter-clockwise)"
        )
    reach = abs(radius) + (0.0 if math.isnan(x) else max(abs(x), abs(y)))
    if reach > r.limits.max_range:  # the whole circle, not only its centre, must be in range
        raise r.param_error(
            3,
            "radius",
            f"{abs(radius):g} m about a centre {reach - abs(radius):.0f} m from the origin "
            f"reaches {reach:.0f} m, beyond the {r.limits.max_range:g} m range",
        )
    return LoiterTurns(r.raw.seq, (x, y), turns, radius, end_depth)


def _return_to_launch(r: ItemReader) -> ReturnToLaunch:
    return ReturnToLaunch(r.raw.seq)


def _land(r: ItemReader) -> Land:
    x, y, _ = r.position(here_allowed=True)  # z checked as ArduSub does, not used
    return Land(r.raw.seq, (x, y))


def _nav_delay(r: ItemReader) -> NavDelay:
    seconds = r.param(1, "delay")
    if seconds == -1.0:
        raise r.param_error(
            1, "delay", "-1 asks for a time of day (params 2-4), and the vehicle has no UTC clock"
        )
    if seconds < 0.0:
        raise r.param_error(1, "delay", f"must be >= 0 s, got {seconds:g}")
    return NavDelay(r.raw.seq, seconds)


def _condition_delay(r: ItemReader) -> ConditionDelay:
    return ConditionDelay(r.raw.seq, r.seconds(1, "delay"))


def _change_speed(r: ItemReader) -> ChangeSpeed:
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


def _condition_yaw(r: ItemReader) -> ConditionYaw:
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


def _jump(r: ItemReader) -> Jump:
    target = r.whole(1, "target", 0, 65535)
    repeat = r.whole(2, "repeat", REPEAT_FOREVER, MAX_REPEAT)
    return Jump(r.raw.seq, target, repeat)


def _set_home(r: ItemReader) -> SetHome:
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


_PARSERS: dict[int, Callable[[ItemReader], MissionItem]] = {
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
