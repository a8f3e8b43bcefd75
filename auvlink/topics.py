"""Bus keys and JSON Schemas: the single source of truth for what travels on ``auv/<sysid>/...``.

Each topic is one frozen dataclass. Its JSON Schema is derived from the dataclass fields (types
and the ``description`` in each field's metadata), so the schema the recorder writes to MCAP,
the validation ``from_json`` applies and the record itself cannot drift apart.

Encoding is plain JSON. Non-finite floats (NaN is common: a sensor channel that is not
measured) become ``null``, which the schemas allow for every float field, and come back as NaN.
"""

from __future__ import annotations

import dataclasses
import json
import math
import typing
from dataclasses import dataclass, field
from functools import cache
from typing import Any, ClassVar, TypeVar

import orjson

KEY_ROOT = "auv"
FOXGLOVE_POSE = "foxglove.PoseInFrame"

R = TypeVar("R", bound="Record")


class TopicError(ValueError):
    """A payload that is not valid JSON for its topic's schema (one clear line)."""


def _doc(text: str) -> Any:
    """A dataclass field carrying its schema description (required, no default)."""
    return field(metadata={"description": text})


class _Json:
    """JSON (de)serialisation and schema validation shared by every record and sub-record.

    Records are slotted dataclasses, not frozen ones: a frozen dataclass is built four times
    slower (1.6 against 0.4 us), and the autopilot builds six every tick.
    """

    __slots__ = ()

    @classmethod
    def json_schema(cls) -> dict:
        """The JSON Schema of this record, derived from its fields."""
        return _object_schema(cls)

    def to_dict(self) -> dict:
        """Plain JSON-ready data: nested dicts and lists, non-finite floats as None."""
        return _plain(self)

    def to_json(self) -> str:
        """Compact JSON; NaN and infinities become null."""
        return self.to_bytes().decode()

    def to_bytes(self) -> bytes:
        """Compact JSON as UTF-8 bytes, what goes on the bus: orjson writes dataclasses
        directly, non-finite floats as null (hot path: a few microseconds per record)."""
        return orjson.dumps(self, option=orjson.OPT_SERIALIZE_NUMPY)

    @classmethod
    def from_dict(cls: type[R], data: Any) -> R:
        """Validate ``data`` against the schema, then build the record (null floats -> NaN)."""
        errors = validate(data, cls.json_schema())
        if errors:
            raise TopicError(f"{cls.__name__}: {errors[0]}")
        return _build(cls, data)

    @classmethod
    def from_json(cls: type[R], payload: str | bytes) -> R:
        """Parse and validate a JSON payload; raises TopicError with one clear line."""
        try:
            data = json.loads(payload)
        except (ValueError, UnicodeDecodeError) as exc:
            raise TopicError(f"{cls.__name__}: not JSON ({exc})") from None
        return cls.from_dict(data)


class Record(_Json):
    """A top-level bus message: its key suffix and schema name are class attributes."""

    __slots__ = ()
    TOPIC: ClassVar[str] = ""
    SCHEMA_NAME: ClassVar[str] = ""

    @classmethod
    def key(cls, sysid: int = 1) -> str:
        """The bus key of this topic for vehicle ``sysid``, e.g. ``auv/1/sim/truth``."""
        return topic_key(sysid, cls.TOPIC)

    @classmethod
    def schema_bytes(cls) -> bytes:
        """The schema as the bytes an MCAP Schema record carries."""
        return _schema_bytes(cls)


@dataclass(slots=True)
class SimTruth(Record):
    """Ground truth from the simulator (never read by the autopilot)."""

    TOPIC: ClassVar[str] = "sim/truth"
    SCHEMA_NAME: ClassVar[str] = "auvlink.SimTruth"

    t: float = _doc("simulation time, s")
    x: float = _doc("north, m")
    y: float = _doc("east, m")
    z: float = _doc("depth, m, positive down")
    psi: float = _doc("yaw from north, clockwise, rad")
    u: float = _doc("surge velocity (body), m/s")
    v: float = _doc("sway velocity (body), m/s")
    w: float = _doc("heave velocity (body), m/s")
    r: float = _doc("yaw rate, rad/s")


def _unknown(text: str) -> Any:
    """A float field that is NaN (null) unless the source knows it."""
    return field(default=math.nan, metadata={"description": text})


@dataclass(slots=True)
class NavEstimate(Record):
    """The autopilot's estimate of the vehicle: from the observers, or the navigation filter's.

    With the ideal pose (ODOMETRY) the pose and velocities are the observers' and the rest is
    null; with the navigation sensors they are the navigation filter's (what the controller
    flies on), with its sensor biases and the variance of each state."""

    TOPIC: ClassVar[str] = "nav/estimate"
    SCHEMA_NAME: ClassVar[str] = "auvlink.NavEstimate"

    t: float = _doc("simulation time, s")
    x: float = _doc("north, m")
    y: float = _doc("east, m")
    z: float = _doc("depth, m, positive down")
    psi: float = _doc("yaw from north, clockwise, rad")
    vx: float = _doc("north velocity, m/s")
    vy: float = _doc("east velocity, m/s")
    vz: float = _doc("down velocity, m/s")
    r: float = _doc("yaw rate, rad/s")
    source: str = field(
        default="observers",
        metadata={"description": "observers (the ideal pose) or filter (the sensors' estimate)"},
    )
    gyro_bias: float = _unknown("gyro yaw-rate bias, rad/s (filter)")
    compass_offset: float = _unknown("compass heading offset, rad (filter)")
    accel_bias: float = _unknown("heave accelerometer bias, m/s^2 (filter)")
    var_x: float = _unknown("variance of x, m^2 (filter)")
    var_y: float = _unknown("variance of y, m^2 (filter)")
    var_z: float = _unknown("variance of z, m^2 (filter)")
    var_psi: float = _unknown("variance of psi, rad^2 (filter)")
    var_vx: float = _unknown("variance of vx, m^2/s^2 (filter)")
    var_vy: float = _unknown("variance of vy, m^2/s^2 (filter)")
    var_vz: float = _unknown("variance of vz, m^2/s^2 (filter)")
    var_gyro_bias: float = _unknown("variance of the gyro bias, rad^2/s^2 (filter)")
    var_compass_offset: float = _unknown("variance of the compass offset, rad^2 (filter)")
    var_accel_bias: float = _unknown("variance of the accelerometer bias, m^2/s^4 (filter)")


@dataclass(slots=True)
class NavInnovation(Record):
    """One sensor reading as the navigation filter judged it: fused, gated by its innovation,
    or refused before (bad data), with the innovation and its normalised square (NIS)."""

    TOPIC: ClassVar[str] = "nav/innovations"
    SCHEMA_NAME: ClassVar[str] = "auvlink.NavInnovation"

    t: float = _doc("simulation time of the sample it was judged at, s")
    sensor: str = _doc("imu, compass, depth, dvl, gps or usbl")
    stamp: float = _doc("the reading's own measurement time, s (a USBL fix's is earlier)")
    verdict: str = _doc(
        "fused, gated, or why it was refused: nonfinite, backwards, future, jump, invalid, too_old"
    )
    innovation: tuple[float, ...] = _doc(
        "measurement minus prediction per component (rad; m; m/s), empty when refused"
    )
    nis: float = _doc("normalised innovation squared, null when refused")
    test_ratio: float = _doc("sqrt(NIS / gate threshold): above 1 gated; null when refused")


@dataclass(slots=True)
class ControlSetpoint(Record):
    """The reference being tracked: position, velocity and acceleration of the four axes."""

    TOPIC: ClassVar[str] = "control/setpoint"
    SCHEMA_NAME: ClassVar[str] = "auvlink.ControlSetpoint"

    t: float = _doc("simulation time, s")
    x: float = _doc("north reference, m")
    y: float = _doc("east reference, m")
    z: float = _doc("depth reference, m")
    psi: float = _doc("yaw reference, rad")
    vx: float = _doc("north velocity reference, m/s")
    vy: float = _doc("east velocity reference, m/s")
    vz: float = _doc("down velocity reference, m/s")
    r: float = _doc("yaw rate reference, rad/s")
    ax: float = _doc("north acceleration reference, m/s^2")
    ay: float = _doc("east acceleration reference, m/s^2")
    az: float = _doc("down acceleration reference, m/s^2")
    r_dot: float = _doc("yaw acceleration reference, rad/s^2")

    @classmethod
    def untracked(cls, t: float) -> ControlSetpoint:
        """No reference at ``t`` (disarmed, MANUAL, a latched navigation failsafe): every axis
        NaN (null on the bus), as PX4's setpoints mark what is not controlled, so the topic
        is there whatever the vehicle does."""
        nan = math.nan
        return cls(t, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan)


@dataclass(slots=True)
class ControlDisturbance(Record):
    """The observers' total-disturbance estimates (the third ESO state) of the four axes."""

    TOPIC: ClassVar[str] = "control/disturbance"
    SCHEMA_NAME: ClassVar[str] = "auvlink.ControlDisturbance"

    t: float = _doc("simulation time, s")
    x: float = _doc("north axis total disturbance, m/s^2")
    y: float = _doc("east axis total disturbance, m/s^2")
    z: float = _doc("down axis total disturbance, m/s^2")
    psi: float = _doc("yaw axis total disturbance, rad/s^2")


@dataclass(slots=True)
class ControlCommand(Record):
    """What the controller applied: body-frame generalised forces and thruster commands."""

    TOPIC: ClassVar[str] = "control/command"
    SCHEMA_NAME: ClassVar[str] = "auvlink.ControlCommand"

    t: float = _doc("simulation time, s")
    X: float = _doc("surge force (body), N")
    Y: float = _doc("sway force (body), N")
    Z: float = _doc("heave force (body), N")
    N: float = _doc("yaw moment, N m")
    thrust: tuple[float, ...] = _doc("normalised thruster commands, -1..1")
    saturated: bool = _doc("true when allocation clamped a thruster (the request was not met)")


@dataclass(slots=True)
class VehicleStatus(Record):
    """Mode, arming, mission progress, failsafe, control-loop timing, failed thrusters."""

    TOPIC: ClassVar[str] = "status"
    SCHEMA_NAME: ClassVar[str] = "auvlink.VehicleStatus"

    t: float = _doc("simulation time, s")
    mode: str = _doc("mode name, e.g. POSHOLD")
    mode_number: int = _doc("mode number (ArduSub custom_mode)")
    armed: bool = _doc("armed")
    mission_seq: int = _doc("current mission item (its MAVLink seq), -1 when none")
    failsafe: str = _doc("failsafes in force joined by +: nav, gcs, pilot; none when none")
    loop_p50_ms: float = _doc("control-loop period, median, ms (wall clock)")
    loop_p99_ms: float = _doc("control-loop period, 99th percentile, ms (wall clock)")
    overruns: int = _doc("control ticks that missed their deadline, since start")
    failed_thrusters: tuple[str, ...] = field(
        default=(),
        metadata={
            "description": "thrusters the autopilot found failed and allocates without "
            "(names from the vehicle file), empty when none; a re-arm clears them"
        },
    )


@dataclass(slots=True)
class PowerStatus(Record):
    """The battery as the autopilot hears it: each smart-battery reading, and its failsafe."""

    TOPIC: ClassVar[str] = "power"
    SCHEMA_NAME: ClassVar[str] = "auvlink.PowerStatus"

    t: float = _doc("simulation time of the reading, s")
    voltage: float = _doc("battery voltage at the terminals, V")
    current: float = _doc("current drawn from the battery, A")
    consumed_mah: float = _doc("charge used since the pack was full, mAh")
    remaining: int = _doc("charge left, percent of the capacity; -1 when not known")
    failsafe: str = _doc("battery failsafe level: none, low or critical")


@dataclass(slots=True)
class Time(_Json):
    """foxglove Time: seconds and nanoseconds."""

    sec: int = _doc("seconds")
    nsec: int = _doc("nanoseconds, 0..999999999")


@dataclass(slots=True)
class Vector3(_Json):
    """foxglove Vector3."""

    x: float = _doc("x")
    y: float = _doc("y")
    z: float = _doc("z")


@dataclass(slots=True)
class Quaternion(_Json):
    """foxglove Quaternion (x, y, z, w)."""

    x: float = _doc("x")
    y: float = _doc("y")
    z: float = _doc("z")
    w: float = _doc("w")


@dataclass(slots=True)
class Pose(_Json):
    """foxglove Pose."""

    position: Vector3 = _doc("position, m")
    orientation: Quaternion = _doc("orientation")


@dataclass(slots=True)
class PoseInFrame(Record):
    """foxglove.PoseInFrame, so that Foxglove's 3D panel shows the vehicle.

    Foxglove draws z up, so the pose is in an ENU frame (``frame_id`` "enu"): x east, y north,
    z up (minus depth), yaw counter-clockwise from east. Use ``from_ned`` to build it.
    """

    TOPIC: ClassVar[str] = "viz/pose"
    SCHEMA_NAME: ClassVar[str] = FOXGLOVE_POSE

    timestamp: Time = _doc("simulation time")
    frame_id: str = _doc("frame of the pose")
    pose: Pose = _doc("pose in that frame")

    @classmethod
    def from_ned(cls, t: float, x: float, y: float, z: float, psi: float) -> PoseInFrame:
        """The ENU display pose of a vehicle at NED (x, y, z, psi) at simulation time t."""
        sec = math.floor(t) if math.isfinite(t) else 0
        nsec = min(int(round((t - sec) * 1e9)), 999_999_999) if math.isfinite(t) else 0
        yaw = math.pi / 2 - psi
        return cls(
            Time(int(sec), nsec),
            "enu",
            Pose(Vector3(y, x, -z), Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))),
        )

    @property
    def t(self) -> float:
        """Simulation time in seconds, like every other record."""
        return self.timestamp.sec + self.timestamp.nsec * 1e-9


RECORD_TYPES: tuple[type[Record], ...] = (
    SimTruth,
    NavEstimate,
    NavInnovation,
    ControlSetpoint,
    ControlDisturbance,
    ControlCommand,
    VehicleStatus,
    PowerStatus,
    PoseInFrame,
)
BY_TOPIC: dict[str, type[Record]] = {r.TOPIC: r for r in RECORD_TYPES}


def topic_key(sysid: int, topic: str) -> str:
    """``auv/<sysid>/<topic>``; sysid must be a MAVLink system id (1..255)."""
    if isinstance(sysid, bool) or not isinstance(sysid, int) or not 1 <= sysid <= 255:
        raise ValueError(f"sysid must be an integer 1..255, not {sysid!r}")
    return f"{KEY_ROOT}/{sysid}/{topic}"


def parse_key(key: str) -> tuple[int, str] | None:
    """(sysid, topic suffix) of an ``auv/<sysid>/<topic>`` key, None if it is not one."""
    parts = key.split("/", 2)
    if len(parts) != 3 or parts[0] != KEY_ROOT or not parts[1].isdigit() or not parts[2]:
        return None
    return int(parts[1]), parts[2]


def record_type_for_key(key: str) -> type[Record] | None:
    """The record type a key carries, None for keys this version does not know."""
    parsed = parse_key(key)
    return BY_TOPIC.get(parsed[1]) if parsed else None


# --- schema derivation -------------------------------------------------------------------


_hints = cache(typing.get_type_hints)


@cache
def _object_schema(cls: type) -> dict:
    hints = _hints(cls)
    properties = {}
    for f in dataclasses.fields(cls):
        prop = dict(_type_schema(hints[f.name]))
        if "description" in f.metadata:
            prop["description"] = f.metadata["description"]
        properties[f.name] = prop
    schema = {
        "type": "object",
        "title": getattr(cls, "SCHEMA_NAME", "") or cls.__name__,
        "description": (cls.__doc__ or "").strip().splitlines()[0],
        "properties": properties,
        "required": list(properties),
        "additionalProperties": False,
    }
    if issubclass(cls, Record):
        schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema


def _type_schema(tp: Any) -> dict:
    if tp is float:
        return {"type": ["number", "null"]}
    if tp is bool:
        return {"type": "boolean"}
    if tp is int:
        return {"type": "integer"}
    if tp is str:
        return {"type": "string"}
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (tuple, list) and args and (origin is list or args[-1] is Ellipsis):
        return {"type": "array", "items": _type_schema(args[0])}
    if dataclasses.is_dataclass(tp):
        return _object_schema(tp)
    raise TypeError(f"no JSON Schema for field type {tp!r}")


@cache
def _schema_bytes(cls: type) -> bytes:
    return json.dumps(_object_schema(cls), separators=(",", ":")).encode()


# --- validation against the derived schemas (the subset they use) ------------------------

_JSON_TYPES: dict[str, tuple[type, ...]] = {
    "number": (int, float),
    "integer": (int,),
    "boolean": (bool,),
    "string": (str,),
    "null": (type(None),),
    "array": (list,),
    "object": (dict,),
}


def validate(data: Any, schema: dict, path: str = "$") -> list[str]:
    """Errors of ``data`` against a schema built here (type, properties, required, items)."""
    kinds = schema.get("type")
    if kinds is not None:
        kinds = [kinds] if isinstance(kinds, str) else kinds
        if not any(_is_type(data, k) for k in kinds):
            return [f"{path}: expected {' or '.join(kinds)}, got {_json_type_name(data)}"]
    errors: list[str] = []
    if isinstance(data, dict):
        props = schema.get("properties", {})
        errors += [
            f"{path}: missing field {k!r}" for k in schema.get("required", ()) if k not in data
        ]
        if schema.get("additionalProperties", True) is False:
            errors += [f"{path}: unknown field {k!r}" for k in data if k not in props]
        for k, sub in props.items():
            if k in data:
                errors += validate(data[k], sub, f"{path}.{k}")
    elif isinstance(data, list) and "items" in schema:
        for i, item in enumerate(data):
            errors += validate(item, schema["items"], f"{path}[{i}]")
    return errors


def _is_type(value: Any, kind: str) -> bool:
    if isinstance(value, bool) and kind in ("number", "integer"):
        return False
    if kind == "number" and isinstance(value, float) and not math.isfinite(value):
        return False
    return isinstance(value, _JSON_TYPES[kind])


def _json_type_name(value: Any) -> str:
    for name in ("boolean", "integer", "number", "string", "null", "array", "object"):
        if _is_type(value, name):
            return name
    return type(value).__name__


# --- conversions -------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    """JSON-ready copy; floats are checked inline (x - x is 0.0 only for finite x): hot path."""
    cls = value.__class__
    if cls is float:
        return value if value - value == 0.0 else None
    if cls is tuple or cls is list:
        return [(v if v - v == 0.0 else None) if v.__class__ is float else _plain(v) for v in value]
    if hasattr(cls, "__dataclass_fields__"):
        return {
            k: (v if v - v == 0.0 else None) if v.__class__ is float else _plain(v)
            for k, v in ((k, getattr(value, k)) for k in _field_names(cls))
        }
    if isinstance(value, float):  # a float subclass such as numpy.float64
        return _plain(float(value))
    tolist = getattr(value, "tolist", None)  # numpy scalars and arrays
    if tolist is not None and not isinstance(value, str | bytes):
        return _plain(tolist())
    return value


@cache
def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def _build(tp: Any, data: Any) -> Any:
    """Typed value of validated JSON data: null floats -> NaN, arrays -> tuples."""
    if tp is float:
        return math.nan if data is None else float(data)
    if dataclasses.is_dataclass(tp):
        hints = _hints(tp)
        return tp(**{f.name: _build(hints[f.name], data[f.name]) for f in dataclasses.fields(tp)})
    origin = typing.get_origin(tp)
    if origin in (tuple, list):
        item = typing.get_args(tp)[0]
        return (
            tuple(_build(item, v) for v in data)
            if origin is tuple
            else [_build(item, v) for v in data]
        )
    return data
