"""Reading one raw item's fields: numbers checked, every frame turned into local NED metres.

A field the vehicle cannot use raises ``MissionError`` naming the item, the field and the
MAV_MISSION_* code a ground station shows.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.geometry import Vec3
from autopilot.core.mission.limits import MissionLimits
from auvlink.geo import GeoOrigin
from auvlink.mavlink.mission_items import command_name, frame_name, xy_scale
from auvlink.records import RawMissionItem

FLOWN_GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    }
)
SUPPORTED_FRAMES = FLOWN_GLOBAL_FRAMES | {mavlink.MAV_FRAME_LOCAL_NED}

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


class ItemReader:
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
