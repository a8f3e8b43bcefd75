"""Vehicle description: the paper's Table 2 plus what a real vehicle also has (thrusters, their
ArduSub motor numbers, buoyancy, a battery, navigation sensors).

A vehicle file is TOML. Every field is checked on load and an error names the line and the
field, so a typo in a vehicle file never turns into a silently different simulation.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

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


Vector3 = tuple[float, float, float]


def bounded(default: Any, low: float, high: float, units: str) -> Any:
    """A sensor field's default and its inclusive bounds (a three-element default: of each
    component) and units: beyond them a value in a vehicle file is a typo or no sensor's."""
    return field(default=default, metadata={"bounds": (low, high, units)})


@dataclass(frozen=True)
class ImuSpec:
    """The inertial unit, sampled at every simulator sample: body-frame (FRD) specific force and
    angular rate, each with white noise of a density (per root hertz, so the per-sample SD is
    density * sqrt(rate)), a turn-on bias and a bias random walk. The defaults are a
    tactical-grade MEMS unit's order (gyro angle random walk 0.7 deg/rt-h, accelerometer 0.5
    mg/rtHz) and equal the estimator's NAV_GYR_NSE, NAV_GBIAS_PNSE, NAV_ACC_NSE and
    NAV_ABIAS_PNSE, so the filter's model is the truth's."""

    gyro_noise: float = bounded(2e-4, 0.0, 0.1, "rad/s/rtHz")
    gyro_bias: Vector3 = bounded((0.0, 0.0, 5e-4), -0.5, 0.5, "rad/s")
    gyro_bias_walk: float = bounded(1e-6, 0.0, 0.01, "rad/s/rts")
    accel_noise: float = bounded(0.005, 0.0, 1.0, "m/s^2/rtHz")
    accel_bias: Vector3 = bounded((0.002, -0.002, 0.01), -5.0, 5.0, "m/s^2")
    accel_bias_walk: float = bounded(1e-4, 0.0, 0.1, "m/s^2/rts")


@dataclass(frozen=True)
class CompassSpec:
    """The magnetometer: the earth's field (NED, gauss) seen in the body frame, plus a hard-iron
    bias (body FRD, mGauss: what ArduPilot's COMPASS_OFS, added to the raw field, cancels at
    -bias) and white noise per axis. The default field is Monterey Bay's magnitude and
    inclination (0.48 G, 61 deg down) without declination, so the magnetic heading is the true
    one; 2.3 mGauss of noise on its 0.23 G horizontal part is the estimator's NAV_MAG_NSE of
    0.01 rad."""

    rate: float = bounded(50.0, 0.1, 1000.0, "Hz")
    earth_field: Vector3 = bounded((0.23, 0.0, 0.42), -1.0, 1.0, "gauss")
    hard_iron: Vector3 = bounded((25.0, -15.0, 40.0), -2000.0, 2000.0, "mGauss")
    noise: float = bounded(2.3, 0.0, 100.0, "mGauss")


@dataclass(frozen=True)
class PressureSpec:
    """The external pressure sensor (a Bar30's place): depth with white noise and an offset,
    reported as the absolute pressure of water of ``specific_gravity`` (the autopilot's
    BARO_SPEC_GRAV, 1.0 by default, turns it back into depth). Noise as NAV_DPTH_NSE."""

    rate: float = bounded(20.0, 0.1, 1000.0, "Hz")
    noise: float = bounded(0.02, 0.0, 5.0, "m")
    bias: float = bounded(0.0, -10.0, 10.0, "m")
    specific_gravity: float = bounded(1.0, 0.9, 1.1, "")
    temperature: float = bounded(15.0, -5.0, 40.0, "degC")


@dataclass(frozen=True)
class DvlSpec:
    """A Doppler velocity log like the Water Linked A50: body-frame velocity over the bottom
    with white noise per axis (NAV_DVL_NSE) at about 5 Hz, bottom lock only between
    ``min_altitude`` and ``max_altitude`` above the seafloor (the A50's 0.05 and 50 m); its
    figure of merit ``fom`` (m/s, the reported velocity SD) gives the message's confidence."""

    rate: float = bounded(5.0, 0.1, 100.0, "Hz")
    noise: float = bounded(0.02, 0.0, 1.0, "m/s")
    min_altitude: float = bounded(0.05, 0.0, 100.0, "m")
    max_altitude: float = bounded(50.0, 0.1, 1000.0, "m")
    fom: float = bounded(0.02, 0.0, 10.0, "m/s")
    """Reported as the message's confidence, 100 (1 - min(fom, 0.4) / 0.4) %."""
    latency: float = bounded(0.0, 0.0, 2.0, "s")
    """From the ping to its message."""


@dataclass(frozen=True)
class GpsSpec:
    """A GPS receiver on the hull, with a fix only while its antenna is out of the water (depth
    below ``max_depth``): horizontal white noise per axis (NAV_GPS_NSE), 5 Hz."""

    rate: float = bounded(5.0, 0.1, 100.0, "Hz")
    noise: float = bounded(2.0, 0.0, 100.0, "m")
    max_depth: float = bounded(0.3, 0.0, 5.0, "m")
    """Deeper, the antenna is under water: no fix."""
    satellites: int = bounded(10, 0.0, 64.0, "")
    """Reported in GPS_INPUT's satellites_visible."""
    latency: float = bounded(0.0, 0.0, 2.0, "s")


@dataclass(frozen=True)
class UsblSpec:
    """An acoustic positioner (Water Linked's Underwater GPS, a USBL): a transceiver on the
    surface at the origin fixes the vehicle about once a second with noise per axis of
    ``noise + range_noise * slant range`` (NAV_USBL_NSE, NAV_USBL_RNSE), delivered after the
    acoustic travel time slant range / ``sound_speed`` plus ``processing`` s; with
    ``outlier_probability`` a fix is off by ``outlier_size`` m in a random direction."""

    rate: float = bounded(1.0, 0.01, 10.0, "Hz")
    noise: float = bounded(0.5, 0.0, 100.0, "m")
    range_noise: float = bounded(0.01, 0.0, 0.2, "m/m")
    sound_speed: float = bounded(1500.0, 1400.0, 1600.0, "m/s")
    processing: float = bounded(0.1, 0.0, 5.0, "s")
    """What the positioner takes beyond the acoustic travel time."""
    outlier_probability: float = bounded(0.01, 0.0, 1.0, "")
    outlier_size: float = bounded(20.0, 0.0, 10000.0, "m")


@dataclass(frozen=True)
class SensorsSpec:
    """The navigation sensors (``[sensors.*]`` of the vehicle file) and the seafloor the DVL
    sees (m below the surface; a scenario may set its own)."""

    seafloor_depth: float = 80.0
    imu: ImuSpec = field(default_factory=ImuSpec)
    compass: CompassSpec = field(default_factory=CompassSpec)
    pressure: PressureSpec = field(default_factory=PressureSpec)
    dvl: DvlSpec = field(default_factory=DvlSpec)
    gps: GpsSpec = field(default_factory=GpsSpec)
    usbl: UsblSpec = field(default_factory=UsblSpec)


SENSOR_NAMES = ("imu", "compass", "pressure", "dvl", "gps", "usbl")
"""The ``[sensors.NAME]`` tables, each a field of SensorsSpec."""
SEAFLOOR_LIMITS = (0.0, 12_000.0)
"""Metres: from the surface to the deepest trench."""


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
    sensors: SensorsSpec = field(default_factory=lambda: SensorsSpec())
    """The navigation sensors the simulator models (sitl/nav_sensors/)."""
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
    "sensors",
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
    sensors = _sensors(doc["sensors"]) if "sensors" in doc else SensorsSpec()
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
        sensors=sensors,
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


def _sensors(table: object) -> SensorsSpec:
    """The ``[sensors]`` section: each sensor's table checked against its spec's bounds; a
    missing field keeps the SensorsSpec default."""
    if not isinstance(table, dict):
        raise VehicleFileError("sensors must be a table", "sensors")
    _no_extra(table, {"seafloor_depth", *SENSOR_NAMES}, "sensors")
    base = SensorsSpec()
    depth = _number(table, "seafloor_depth", "sensors", default=base.seafloor_depth)
    low, high = SEAFLOOR_LIMITS
    if not (math.isfinite(depth) and low < depth <= high):
        raise VehicleFileError(
            f"sensors.seafloor_depth must be above {low:g} and at most {high:g} m, got {depth!r}",
            "sensors.seafloor_depth",
        )
    specs = {name: _sensor(table, name, getattr(base, name)) for name in SENSOR_NAMES}
    dvl = specs["dvl"]
    if not dvl.min_altitude < dvl.max_altitude:
        raise VehicleFileError(
            f"sensors.dvl.min_altitude must be below max_altitude, got {dvl.min_altitude:g} "
            f">= {dvl.max_altitude:g} m",
            "sensors.dvl.min_altitude",
        )
    return SensorsSpec(seafloor_depth=depth, **specs)


def _sensor(sensors: dict, name: str, default):
    """One sensor's table, every field within the bounds its spec declares."""
    where = f"sensors.{name}"
    table = sensors.get(name, {})
    if not isinstance(table, dict):
        raise VehicleFileError(f"{where} must be a table", where)
    limits = {f.name: f.metadata["bounds"] for f in fields(default)}
    _no_extra(table, limits, where)
    values = {}
    for key, (low, high, units) in limits.items():
        field_name = f"{where}.{key}"
        current = getattr(default, key)
        if key not in table:
            continue
        raw = table[key]
        if isinstance(current, tuple):
            if not isinstance(raw, list) or len(raw) != 3:
                raise VehicleFileError(f"{field_name} must be three numbers [x, y, z]", field_name)
            values[key] = tuple(_bounded(field_name, v, low, high, units) for v in raw)
        elif isinstance(current, int):
            value = _bounded(field_name, raw, low, high, units)
            if not isinstance(raw, int):
                raise VehicleFileError(
                    f"{field_name} must be a whole number, got {raw!r}", field_name
                )
            values[key] = int(value)
        else:
            values[key] = _bounded(field_name, raw, low, high, units)
    return replace(default, **values)


def _bounded(field_name: str, value: object, low: float, high: float, units: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise VehicleFileError(f"{field_name} must be a number, got {value!r}", field_name)
    if not (math.isfinite(value) and low <= value <= high):
        raise VehicleFileError(
            f"{field_name} must be from {low:g} to {high:g}{' ' + units if units else ''}, "
            f"got {value!r}",
            field_name,
        )
    return float(value)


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
