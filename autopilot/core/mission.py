"""Mission items as the vehicle understands them, and the checks that turn raw items into them.

The mission protocol layer hands over ``RawMissionItem`` records exactly as MAVLink carried
them; ``interpret`` converts every frame to local NED metres about the geodetic origin and
refuses, with the MAV_MISSION_* code a ground station can show, anything the vehicle cannot
fly. A refused upload raises before anything is built, so the mission in force stays as it was.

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
from auvlink.mavlink.mission_items import command_name, frame_name, xy_scale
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

_PARAM_ERRORS = {
    1: mavlink.MAV_MISSION_INVALID_PARAM1,
    2: mavlink.MAV_MISSION_INVALID_PARAM2,
    3: mavlink.MAV_MISSION_INVALID_PARAM3,
    4: mavlink.MAV_MISSION_INVALID_PARAM4,
}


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


@dataclass(frozen=True)
class Waypoint:
    """Go to ``position`` (NED m), then hold ``hold`` s once inside ``acceptance_radius`` m.

    ``yaw`` (rad) sets an absolute heading that stays in force; NaN keeps the heading mode.
    """

    seq: int
    position: Vec3
    hold: float
    acceptance_radius: float
    yaw: float = math.nan


@dataclass(frozen=True)
class LoiterTurns:
    """A helix about ``centre`` (x, y): ``turns`` turns, clockwise seen from above if radius > 0.

    It starts at the vehicle's bearing from the centre and its depth when the item begins and
    reaches ``end_depth`` linearly over the turns.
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
class ChangeSpeed:
    """Speed along the path (m/s) from here on; None keeps the speed in force (MAVLink's -1)."""

    seq: int
    speed: float | None


@dataclass(frozen=True)
class ConditionYaw:
    """Absolute heading (rad, wrapped to (-pi, pi]) held until another item changes it."""

    seq: int
    heading: float


MissionItem = Waypoint | LoiterTurns | ChangeSpeed | ConditionYaw


@dataclass(frozen=True)
class Mission:
    """The interpreted mission: items in flying order, item i having seq i."""

    items: tuple[MissionItem, ...] = ()

    def __len__(self) -> int:
        return len(self.items)


def interpret(items: list[RawMissionItem], origin: GeoOrigin, limits: MissionLimits) -> Mission:
    """Check and convert raw items; raise MissionError at the first one the vehicle cannot fly."""
    parsed: list[MissionItem] = []
    for index, raw in enumerate(items):
        if raw.seq != index:
            raise MissionError(
                mavlink.MAV_MISSION_INVALID_SEQUENCE,
                raw.seq,
                f"item at position {index} has seq {raw.seq}: items must be numbered 0..n-1",
            )
        parser = _PARSERS.get(raw.command)
        if parser is None:
            raise MissionError(
                mavlink.MAV_MISSION_UNSUPPORTED,
                raw.seq,
                f"item {raw.seq} ({command_name(raw.command)}): command is not supported "
                "(supported: NAV_WAYPOINT, NAV_LOITER_TURNS, DO_CHANGE_SPEED, CONDITION_YAW)",
            )
        parsed.append(parser(_ItemReader(raw, origin, limits)))
    return Mission(tuple(parsed))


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

    def param_error(self, n: int, name: str, problem: str) -> MissionError:
        return self.fail(_PARAM_ERRORS[n], f"param{n} ({name})", problem)

    def position(self) -> Vec3:
        """The item's x, y, z as local NED metres, checked against depth and range limits."""
        raw, limits = self.raw, self.limits
        if raw.frame not in SUPPORTED_FRAMES:
            raise MissionError(
                mavlink.MAV_MISSION_UNSUPPORTED_FRAME,
                raw.seq,
                f"{self.where}: frame {frame_name(raw.frame)} is not supported "
                "(use LOCAL_NED, GLOBAL or GLOBAL_RELATIVE_ALT, or their _INT forms)",
            )
        x_field, y_field = self._coordinate(5, "x"), self._coordinate(6, "y")
        z = float(raw.z)
        if not math.isfinite(z):
            raise self.fail(mavlink.MAV_MISSION_INVALID_PARAM7, "z", f"must be a number, got {z}")
        scale = xy_scale(raw.frame) if raw.is_int else 1.0
        if raw.frame in FLOWN_GLOBAL_FRAMES:
            lat, lon = x_field / scale, y_field / scale
            if abs(lat) > 90.0:
                raise self.fail(
                    mavlink.MAV_MISSION_INVALID_PARAM5_X, "x (latitude)", f"{lat} is not in +-90"
                )
            if abs(lon) > 180.0:
                raise self.fail(
                    mavlink.MAV_MISSION_INVALID_PARAM6_Y, "y (longitude)", f"{lon} is not in +-180"
                )
            x, y, depth = self.origin.to_local(lat, lon, z)
            where_z = "z (altitude, negative below the surface)"
        else:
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

    def _coordinate(self, n: int, name: str) -> float:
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
    position = r.position()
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


def _loiter_turns(r: _ItemReader) -> LoiterTurns:
    x, y, end_depth = r.position()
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
    heading = r.param(1, "heading")
    relative = r.param(4, "relative", allow_nan=True)
    if not (math.isnan(relative) or relative == 0.0):
        raise r.param_error(
            4, "relative", "must be 0: only absolute headings are supported (param1, degrees)"
        )
    return ConditionYaw(r.raw.seq, wrap_angle(math.radians(heading)))


_PARSERS: dict[int, Callable[[_ItemReader], MissionItem]] = {
    mavlink.MAV_CMD_NAV_WAYPOINT: _waypoint,
    mavlink.MAV_CMD_NAV_LOITER_TURNS: _loiter_turns,
    mavlink.MAV_CMD_DO_CHANGE_SPEED: _change_speed,
    mavlink.MAV_CMD_CONDITION_YAW: _condition_yaw,
}
