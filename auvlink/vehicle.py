"""Vehicle description: the paper's Table 2 plus what a real vehicle also has (thrusters, their
ArduSub motor numbers, buoyancy, a battery).

A vehicle file is TOML. Every field is checked on load and an error names the line and the
field, so a typo in a vehicle file never turns into a silently different simulation.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from auvlink.files import read_user_text
from auvlink.mavlink.motor_frames import FRAME_CONFIG, FRAME_CONFIG_CUSTOM, FRAMES, motor_direction
from auvlink.toml_lines import TomlLines


class VehicleFileError(ValueError):
    """A vehicle file that cannot describe a vehicle; the message names the line and field.

    ``field`` is the field's path (``battery.capacity``, ``thrusters[2].motor``) where the
    error is about one field: the parser finds its line from it.
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Damping:
    """Linear plus quadratic damping coefficient: d = linear + quadratic * |speed|."""

    linear: float
    quadratic: float

    def at(self, speed: float) -> float:
        return self.linear + self.quadratic * abs(speed)


@dataclass(frozen=True)
class Thruster:
    """One fixed thruster: position in the body frame and the direction its thrust acts along.

    Horizontal thrusters act in the body x-y plane at ``angle`` from the bow (radians, positive
    to starboard); vertical ones act along body z (down). ``max_thrust`` bounds |thrust| in N,
    ``math.inf`` for the paper's unlimited case.
    """

    name: str
    x: float
    y: float
    angle: float = 0.0
    vertical: bool = False
    max_thrust: float = math.inf
    motor: int | None = None
    """ArduSub's motor number of this thruster (SERVO_OUTPUT_RAW servoN_raw), None: its place
    in the thruster list (the actuator channel) is its output number."""
    motor_direction: int = 1
    """+1 when a positive thrust is a positive output of that motor (PWM above 1500), -1 when
    the motor's factors point the other way; found from the geometry (motor_frames.py)."""

    def generalised_force(self) -> tuple[float, float, float, float]:
        """Column of the allocation matrix: (X, Y, Z, N) per newton of thrust."""
        if self.vertical:
            return (0.0, 0.0, 1.0, 0.0)
        cx, cy = math.cos(self.angle), math.sin(self.angle)
        return (cx, cy, 0.0, self.x * cy - self.y * cx)


@dataclass(frozen=True)
class BatterySpec:
    """The pack the simulator draws from and the autopilot's battery monitor is set up for.

    Open-circuit voltage follows the state of charge along three points: ``empty_voltage``
    empty, ``nominal_voltage`` at half charge, ``full_voltage`` full, linear between (a
    lithium pack's plateau is flatter, its ends steeper: this is the simple curve). The
    terminal voltage is that less the current through ``internal_resistance``. The current is
    ``hotel_current`` (computer, sensors, lights) whenever powered, plus for each thruster
    ``thruster_current * |thrust / max_thrust| ** 1.5``: by momentum theory a propeller's
    power grows as thrust to the 3/2, and at a bus voltage that barely moves the current does.
    """

    capacity: float
    """Ah when full."""
    full_voltage: float
    nominal_voltage: float
    empty_voltage: float
    thruster_current: float
    """A drawn by one thruster at its max_thrust."""
    internal_resistance: float = 0.0
    hotel_current: float = 0.0

    @property
    def capacity_mah(self) -> float:
        return self.capacity * 1000.0

    def open_circuit_voltage(self, charge: float) -> float:
        """Volts at rest with ``charge`` (0..1) of the capacity left."""
        c = min(1.0, max(0.0, charge))
        if c < 0.5:
            return self.empty_voltage + (self.nominal_voltage - self.empty_voltage) * c * 2.0
        return self.nominal_voltage + (self.full_voltage - self.nominal_voltage) * (c - 0.5) * 2.0

    def thruster_draw(self, fraction: float) -> float:
        """Amps one thruster draws at ``fraction`` (-1..1) of its max_thrust."""
        f = min(1.0, abs(fraction))
        return self.thruster_current * f * math.sqrt(f)


@dataclass(frozen=True)
class VehicleParams:
    """Rigid-body and hydrodynamic parameters of the 4-DOF model (surge, sway, heave, yaw)."""

    name: str
    m11: float
    m22: float
    m33: float
    m44: float
    d11: Damping
    d22: Damping
    d33: Damping
    d44: Damping
    thrusters: tuple[Thruster, ...] = ()
    thruster_time_constant: float = 0.0
    net_buoyancy: float = 0.0
    physics_rate: float = 400.0
    max_depth: float = 1200.0
    frame: str | None = None
    """ArduSub frame whose motor numbers the thrusters carry (``motor_frames.FRAMES``)."""
    battery: BatterySpec | None = None
    source: str = "<built-in>"
    extras: dict = field(default_factory=dict, compare=False)
    text: str = field(default="", compare=False, repr=False)
    """The vehicle file as read, for the record of a run (MCAP metadata)."""

    def __post_init__(self) -> None:
        for name in ("m11", "m22", "m33", "m44"):
            _require_positive(name, getattr(self, name))
        for name in ("d11", "d22", "d33", "d44"):
            d = getattr(self, name)
            _require_finite_nonneg(f"{name}.linear", d.linear)
            _require_finite_nonneg(f"{name}.quadratic", d.quadratic)
        _require_finite_nonneg("thruster_time_constant", self.thruster_time_constant)
        if not math.isfinite(self.net_buoyancy):
            raise VehicleFileError("net_buoyancy must be a finite number of newtons")
        _require_positive("physics_rate", self.physics_rate)
        _require_positive("max_depth", self.max_depth)

    @property
    def frame_config(self) -> int:
        """ArduSub's FRAME_CONFIG for the thrusters: their frame's, or 7 (custom) without one."""
        return FRAME_CONFIG.get(self.frame or "", FRAME_CONFIG_CUSTOM)

    def scaled(self, **factors: float) -> VehicleParams:
        """A copy with parameters multiplied, e.g. ``scaled(m11=1.2, d11=1.2)`` (eqs. 37-38)."""
        changes: dict = {}
        for name, k in factors.items():
            if not math.isfinite(k) or k <= 0:
                raise VehicleFileError(f"scale factor for {name} must be positive, got {k}")
            value = getattr(self, name, None)
            if isinstance(value, Damping):
                changes[name] = Damping(value.linear * k, value.quadratic * k)
            elif name in ("m11", "m22", "m33", "m44"):
                changes[name] = value * k
            else:
                raise VehicleFileError(f"{name} is not a mass or damping parameter")
        return replace(self, **changes)

    def unlimited(self) -> VehicleParams:
        """The paper's idealisation: the same thrusters with no thrust limit and no lag."""
        return replace(
            self,
            thrusters=tuple(replace(t, max_thrust=math.inf) for t in self.thrusters),
            thruster_time_constant=0.0,
        )


def _require_positive(name: str, value: float) -> None:
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise VehicleFileError(f"{name} must be a positive finite number, got {value!r}")


def _require_finite_nonneg(name: str, value: float) -> None:
    if not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
        raise VehicleFileError(f"{name} must be a non-negative finite number, got {value!r}")


BUNDLED = ("auv",)


def load_vehicle(name_or_path: str | Path) -> VehicleParams:
    """Load a bundled vehicle by name (``auv``) or a vehicle file by path."""
    text_name = str(name_or_path)
    if text_name in BUNDLED:
        ref = resources.files("auvlink") / "vehicles" / f"{text_name}.toml"
        return parse_vehicle(ref.read_text(), source=f"bundled:{text_name}")
    path = Path(name_or_path)
    if not path.is_file():
        raise VehicleFileError(
            f"no vehicle '{text_name}': not a bundled name ({', '.join(BUNDLED)}) nor a file"
        )
    return parse_vehicle(read_user_text(path, VehicleFileError), source=str(path))


def parse_vehicle(text: str, source: str = "<string>") -> VehicleParams:
    """Parse vehicle TOML text; raise VehicleFileError naming the offending field."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise VehicleFileError(f"{source}: not valid TOML: {exc}") from exc
    try:
        return replace(_from_doc(doc, source), text=text)
    except VehicleFileError as exc:
        line = TomlLines(text).locate(exc.field) if exc.field else None
        where = f"{source}:{line}" if line is not None else source
        raise VehicleFileError(f"{where}: {exc}", exc.field) from None


_TOP_KEYS = {
    "name", "mass", "damping", "thrusters", "thruster", "simulation", "limits", "battery",
}  # fmt: skip


def _from_doc(doc: dict, source: str) -> VehicleParams:
    unknown = set(doc) - _TOP_KEYS
    if unknown:
        raise VehicleFileError(f"unknown section or field: {', '.join(sorted(unknown))}")
    mass = _table(doc, "mass")
    damping = _table(doc, "damping")
    masses = {k: _number(mass, k, "mass") for k in ("m11", "m22", "m33", "m44")}
    _no_extra(mass, masses, "mass")
    dampings = {}
    for k in ("d11", "d22", "d33", "d44"):
        pair = damping.get(k)
        if (
            not isinstance(pair, list)
            or len(pair) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in pair)
        ):
            raise VehicleFileError(f"damping.{k} must be [linear, quadratic] numbers")
        dampings[k] = Damping(float(pair[0]), float(pair[1]))
    _no_extra(damping, dampings, "damping")
    thr_doc = doc.get("thruster", {})
    if not isinstance(thr_doc, dict):
        raise VehicleFileError("thruster must be a table")
    tau = _number(thr_doc, "time_constant", "thruster", default=0.0)
    default_max = _number(thr_doc, "max_thrust", "thruster", default=math.inf)
    frame = _frame(thr_doc)
    _no_extra(thr_doc, {"time_constant", "max_thrust", "frame"}, "thruster")
    thrusters = tuple(
        _thruster(i, t, default_max, frame) for i, t in enumerate(doc.get("thrusters", []))
    )
    _distinct_motors(thrusters, frame)
    battery = _battery(doc["battery"], thrusters) if "battery" in doc else None
    sim = doc.get("simulation", {})
    rate = _number(sim, "physics_rate", "simulation", default=400.0)
    buoy = _number(sim, "net_buoyancy", "simulation", default=0.0)
    _no_extra(sim, {"physics_rate", "net_buoyancy"}, "simulation")
    limits = doc.get("limits", {})
    max_depth = _number(limits, "max_depth", "limits", default=1200.0)
    _no_extra(limits, {"max_depth"}, "limits")
    name = doc.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise VehicleFileError("name must be a non-empty string")
    return VehicleParams(
        name=name,
        **masses,
        **dampings,
        thrusters=thrusters,
        thruster_time_constant=tau,
        net_buoyancy=buoy,
        physics_rate=rate,
        max_depth=max_depth,
        frame=frame,
        battery=battery,
        source=source,
    )


def _table(doc: dict, key: str) -> dict:
    value = doc.get(key)
    if not isinstance(value, dict):
        raise VehicleFileError(f"missing section [{key}]", key)
    return value


def _number(table: dict, key: str, section: str, default: float | None = None) -> float:
    if key not in table:
        if default is None:
            raise VehicleFileError(f"{section}.{key} is missing", section)
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise VehicleFileError(
            f"{section}.{key} must be a number, got {value!r}", f"{section}.{key}"
        )
    return float(value)


def _no_extra(table: dict, known, section: str) -> None:
    extra = set(table) - set(known)
    if extra:
        first = sorted(extra)[0]
        raise VehicleFileError(f"unknown field {section}.{first}", f"{section}.{first}")


def _frame(thr_doc: dict) -> str | None:
    frame = thr_doc.get("frame")
    if frame is not None and frame not in FRAMES:
        raise VehicleFileError(
            f"thruster.frame must be one of {', '.join(FRAMES)}, got {frame!r}", "thruster.frame"
        )
    return frame


def _motor(where: str, t: dict, frame: str | None, geometry: tuple) -> tuple[int | None, int]:
    """The thruster's ArduSub motor number and direction, checked against the frame."""
    if "motor" not in t:
        if frame is not None:
            raise VehicleFileError(
                f"{where}.motor is missing: [thruster] frame {frame} numbers every thruster",
                where,
            )
        return None, 1
    motor = t["motor"]
    field = f"{where}.motor"
    if isinstance(motor, bool) or not isinstance(motor, int):
        raise VehicleFileError(f"{field} must be a motor number, got {motor!r}", field)
    if frame is None:
        raise VehicleFileError(f"{field} needs [thruster] frame (whose motor it is)", field)
    try:
        return motor, motor_direction(frame, motor, *geometry)
    except ValueError as exc:
        raise VehicleFileError(f"{field}: {exc}", field) from None


def _distinct_motors(thrusters: tuple[Thruster, ...], frame: str | None) -> None:
    seen: dict[int, int] = {}
    for i, t in enumerate(thrusters):
        if t.motor is None:
            continue
        if t.motor in seen:
            raise VehicleFileError(
                f"thrusters[{i}].motor: motor {t.motor} of {frame} is thrusters[{seen[t.motor]}] "
                "already",
                f"thrusters[{i}].motor",
            )
        seen[t.motor] = i


BATTERY_LIMITS = {
    "capacity": (0.0, 10_000.0, "Ah"),
    "full_voltage": (0.0, 1000.0, "V"),
    "nominal_voltage": (0.0, 1000.0, "V"),
    "empty_voltage": (0.0, 1000.0, "V"),
    "thruster_current": (0.0, 10_000.0, "A"),
    "internal_resistance": (0.0, 10.0, "ohm"),
    "hotel_current": (0.0, 1000.0, "A"),
}
"""Bounds of each [battery] field: capacity, voltages and thruster current above the low
bound, the resistance and hotel current from it; anything past the high bound is a typo."""
_BATTERY_REQUIRED = ("capacity", "full_voltage", "nominal_voltage", "empty_voltage",
                     "thruster_current")  # fmt: skip


def _battery(table: object, thrusters: tuple[Thruster, ...]) -> BatterySpec:
    if not isinstance(table, dict):
        raise VehicleFileError("battery must be a table", "battery")
    _no_extra(table, BATTERY_LIMITS, "battery")
    values = {}
    for key, (low, high, units) in BATTERY_LIMITS.items():
        field = f"battery.{key}"
        value = _number(table, key, "battery", default=None if key in _BATTERY_REQUIRED else 0.0)
        above = value > low if key in _BATTERY_REQUIRED else value >= low
        if not (math.isfinite(value) and above and value <= high):
            bound = "above" if key in _BATTERY_REQUIRED else "from"
            raise VehicleFileError(
                f"{field} must be {bound} {low:g} and at most {high:g} {units}, got {value!r}",
                field,
            )
        values[key] = value
    spec = BatterySpec(**values)
    if not spec.empty_voltage < spec.nominal_voltage < spec.full_voltage:
        raise VehicleFileError(
            "battery.nominal_voltage must lie between empty_voltage and full_voltage, got "
            f"{spec.empty_voltage:g} < {spec.nominal_voltage:g} < {spec.full_voltage:g} V",
            "battery.nominal_voltage",
        )
    most = spec.hotel_current + spec.thruster_current * len(thrusters)
    if most * spec.internal_resistance >= spec.empty_voltage:
        raise VehicleFileError(
            f"battery.internal_resistance: at full thrust ({most:g} A) the pack would sag "
            f"{most * spec.internal_resistance:g} V, below zero volts",
            "battery.internal_resistance",
        )
    return spec


def _thruster(index: int, t: dict, default_max: float, frame: str | None) -> Thruster:
    where = f"thrusters[{index}]"
    if not isinstance(t, dict):
        raise VehicleFileError(f"{where} must be a table", where)
    known = {"name", "x", "y", "angle_deg", "vertical", "max_thrust", "motor"}
    _no_extra(t, known, where)
    vertical = t.get("vertical", False)
    if not isinstance(vertical, bool):
        raise VehicleFileError(f"{where}.vertical must be true or false", f"{where}.vertical")
    max_thrust = _number(t, "max_thrust", where, default=default_max)
    if not max_thrust > 0:
        raise VehicleFileError(f"{where}.max_thrust must be positive", f"{where}.max_thrust")
    x, y = _number(t, "x", where), _number(t, "y", where)
    angle = math.radians(_number(t, "angle_deg", where, default=0.0))
    motor, direction = _motor(where, t, frame, (x, y, angle, vertical))
    return Thruster(
        name=str(t.get("name", f"t{index + 1}")),
        x=x,
        y=y,
        angle=angle,
        vertical=vertical,
        max_thrust=max_thrust,
        motor=motor,
        motor_direction=direction,
    )
