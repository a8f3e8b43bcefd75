"""Scenario files: timed disturbances and faults for ``sitl --scenario NAME|FILE``.

A scenario is TOML. Every field is checked on load, and an error names the file, the line, the
event and the field, so a typo never turns into a silently different experiment::

    name = "paper-robustness"         # optional, default: the file's stem
    description = "..."               # optional
    time_base = "armed"               # optional: "armed" (default) or "simulation"
    seafloor_depth = 40.0             # optional, m: the DVL's bottom (default: the vehicle's)

    [[event]]
    at = 0.0                          # s, >= 0, on the time base's clock
    type = "parameters"
    scale = { m11 = 1.2, m33 = 1.2, d11 = 1.2, d33 = 1.2 }

``time_base = "armed"`` counts event times from the moment the vehicle is first armed, so a run
is repeatable however long the set-up took; ``"simulation"`` counts from t = 0. Event types and
their fields (SI units; angles in degrees, as the ``_deg`` names say; NED: x north, y east,
z down); ``duration`` (s, > 0) makes a lasting event end by itself, without it the event lasts
for the rest of the run:

- ``current``: ``north``, ``east``, ``down`` (m/s), or ``speed`` (m/s) and ``towards_deg``
  (where the water flows to, clockwise from north) with an optional ``down``. The constant base
  current, replacing the one before.
- ``current-sinusoid``: an amplitude given as for ``current``; ``period`` (s: one number, or a
  table ``{ north = .., east = .., down = .. }``); ``phase_deg``; ``duration``. Added to the base.
- ``current-gust``: as ``current``, plus ``duration`` (required). Added to the base meanwhile.
- ``parameters``: ``scale``, a table of factors > 0 for m11, m22, m33, m44, d11, d22, d33, d44
  that multiply the values in force (the paper's eqs. 37-38).
- ``displacement``: ``dx``, ``dy``, ``dz`` (m), ``dpsi_deg``. The vehicle is moved at once.
- ``nav-noise``: standard deviations ``x``, ``y``, ``z`` (m), ``psi_deg``, all >= 0. White noise
  on the fix from then on, replacing the noise before.
- ``nav-bias``: ``x``, ``y``, ``z`` (m), ``psi_deg``; ``duration``. An offset added to the fix.
- ``nav-dropout``: ``duration``. No navigation fix at all.
- ``thruster-fault``: ``thruster`` (its name, or its index from 0 in the vehicle's thruster
  list); ``efficiency`` in 0..1 (default 0: failed); ``duration``.
- ``link``: ``loss``, ``duplicate``, ``reorder`` (probabilities in 0..1), ``delay`` (s);
  ``direction`` ("both", the default, "to-autopilot", "from-autopilot"); ``duration``.
- ``battery-drain``: ``remaining`` (0..1, required): the share of the capacity left, at once.
- ``battery-fault``: ``voltage_drop`` (V) and ``extra_current`` (A), both >= 0, at least one
  above 0; ``duration``. Battery events need a vehicle with a ``[battery]`` section.
- ``leak``: ``duration``. Water in the electronics enclosure: its leak detector reads wet.
- ``enclosure-overheat``: ``rise`` (degC, > 0, required), ``ramp`` (s, >= 0: how long the rise
  takes, 0 a step); ``duration``. The enclosure's air warms, and its sealed pressure with it.

Faults of the navigation sensors (``sitl --nav sensors``; ``nav-noise`` and ``nav-bias`` act on
the ideal fix of ``--nav ideal``, ``nav-dropout`` on both):

- ``dvl-lock-loss``: ``duration``. The DVL reports no bottom lock.
- ``compass-bias``: ``x``, ``y``, ``z`` (mGauss, body FRD, at least one not 0); ``duration``. Added
  to the compass's hard-iron bias.
- ``gps-loss``: ``duration``. No GPS fix even at the surface (under water there is none anyway).
- ``usbl-outliers``: ``probability`` (0..1, required), ``size`` (m, > 0; default the vehicle's
  outlier_size); ``duration``. That share of the acoustic fixes is off by ``size``.
- ``usbl-dropout``: ``duration``. No acoustic fix.
- ``imu-bias-drift``: ``gyro_x_deg``, ``gyro_y_deg``, ``gyro_z_deg`` (deg/s gained per second)
  and ``accel_x``, ``accel_y``, ``accel_z`` (m/s^2 gained per second), body FRD, at least one
  not 0; ``duration``. The biases grow from the event's time until it ends.

When lasting events overlap, currents, enclosure heat and IMU drifts add up; for a thruster,
the navigation bias, the compass bias, the USBL's outliers, the battery and each direction of
the link the latest in force wins. The bundled
sitl/scenarios/example.toml shows every type with comments.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import get_args

from auvlink.files import read_user_text
from auvlink.toml_lines import TomlLines
from auvlink.vehicle import SEAFLOOR_LIMITS, VehicleParams
from sitl.events import (
    BATTERY_EVENTS,
    BatteryDrain,
    BatteryFault,
    CompassBias,
    CurrentGust,
    CurrentSinusoid,
    Displacement,
    DvlLockLoss,
    EnclosureOverheat,
    Event,
    GpsLoss,
    ImuBiasDrift,
    Leak,
    LinkDirection,
    LinkFault,
    NavBias,
    NavDropout,
    OceanCurrent,
    ParameterScale,
    PositionNoise,
    ThrusterFault,
    TimeBase,
    UsblDropout,
    UsblOutliers,
    Vector3,
)
from sitl.link_impairment import LinkSettings


class ScenarioError(ValueError):
    """A scenario file that cannot be run; the message names the line, the event and the field."""


@dataclass(frozen=True)
class Scenario:
    """A named list of timed events and the clock their times count on."""

    name: str
    description: str
    time_base: TimeBase
    events: tuple[Event, ...]
    source: str = "<string>"
    seafloor_depth: float | None = None
    """m below the surface, for the DVL; None: the vehicle file's."""
    text: str = field(default="", compare=False, repr=False)
    """The scenario file as read, for the record of a run (MCAP metadata)."""


def bundled_scenarios() -> tuple[str, ...]:
    """Names of the scenarios shipped in sitl/scenarios."""
    folder = resources.files("sitl") / "scenarios"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


def load_scenario(name_or_path: str | Path, vehicle: VehicleParams | None = None) -> Scenario:
    """Load a bundled scenario by name (``paper-robustness``) or a scenario file by path.

    With ``vehicle``, thruster names and indices are checked against it too.
    """
    text_name = str(name_or_path)
    bundled = bundled_scenarios()
    if text_name in bundled:
        ref = resources.files("sitl") / "scenarios" / f"{text_name}.toml"
        return parse_scenario(ref.read_text(), f"bundled:{text_name}", vehicle)
    path = Path(name_or_path)
    if not path.is_file():
        raise ScenarioError(
            f"no scenario '{text_name}': not a bundled name ({', '.join(bundled)}) nor a file"
        )
    return parse_scenario(read_user_text(path, ScenarioError), str(path), vehicle)


def parse_scenario(
    text: str, source: str = "<string>", vehicle: VehicleParams | None = None
) -> Scenario:
    """Parse scenario TOML text; raise ScenarioError naming the line, event and field."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from exc
    where = TomlLines(text)
    try:
        default_name = Path(source.removeprefix("bundled:")).name.removesuffix(".toml")
        name, description, time_base, seafloor = _header(doc, default_name)
    except _FieldError as exc:
        line = where.top_level(exc.field)
        raise ScenarioError(f"{_at(source, line)}field {exc.field}: {exc.problem}") from None
    tables = doc.get("event", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        line = where.top_level("event")
        raise ScenarioError(f"{_at(source, line)}events must be [[event]] tables")
    names = tuple(t.name for t in vehicle.thrusters) if vehicle else None
    events = []
    for n, table in enumerate(tables, start=1):
        try:
            event = _event(table, names)
            if (
                vehicle is not None
                and vehicle.battery is None
                and isinstance(event, BATTERY_EVENTS)
            ):
                raise _FieldError("type", f"vehicle '{vehicle.name}' has no [battery] section")
            events.append(event)
        except _FieldError as exc:
            kind = table.get("type")
            what = f"event {n}" + (f" ({kind})" if isinstance(kind, str) else "")
            line = where.in_array("event", n, exc.field.split(".")[0])
            raise ScenarioError(
                f"{_at(source, line)}{what}, field {exc.field}: {exc.problem}"
            ) from None
    ordered = tuple(sorted(events, key=lambda e: e.t))
    return Scenario(
        name, description, time_base, ordered, source, seafloor_depth=seafloor, text=text
    )


def _at(source: str, line: int | None) -> str:
    return f"{source}:{line}: " if line is not None else f"{source}: "


class _FieldError(Exception):
    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field}: {problem}")
        self.field = field
        self.problem = problem


_HEADER_KEYS = ("name", "description", "time_base", "seafloor_depth", "event")


def _header(doc: dict, default_name: str) -> tuple[str, str, TimeBase, float | None]:
    for key in doc:
        if key not in _HEADER_KEYS:
            raise _FieldError(key, f"unknown ({', '.join(_HEADER_KEYS)})")
    name = doc.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise _FieldError("name", f"must be a non-empty string, got {name!r}")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise _FieldError("description", f"must be a string, got {description!r}")
    time_base = doc.get("time_base", "armed")
    if time_base not in get_args(TimeBase):
        raise _FieldError("time_base", f"must be 'armed' or 'simulation', got {time_base!r}")
    seafloor = None
    if "seafloor_depth" in doc:
        seafloor = _finite("seafloor_depth", doc["seafloor_depth"])
        low, high = SEAFLOOR_LIMITS
        if not low < seafloor <= high:
            raise _FieldError(
                "seafloor_depth", f"must be above {low:g} and at most {high:g} m, got {seafloor:g}"
            )
    return name, description, time_base, seafloor


class _Table:
    """One [[event]] table, read field by field; what is never read is an unknown field."""

    def __init__(self, doc: dict, kind: str) -> None:
        self.doc = doc
        self.kind = kind
        self.read = {"at", "type"}

    def has(self, key: str) -> bool:
        return key in self.doc

    def number(
        self,
        key: str,
        default: float = 0.0,
        low: float = -math.inf,
        high: float = math.inf,
        above_low: bool = False,
    ) -> float:
        """A finite number in [low, high] (or (low, high] with ``above_low``), else default."""
        self.read.add(key)
        if key not in self.doc:
            return default
        value = _finite(key, self.doc[key])
        if not (low < value if above_low else low <= value) or value > high:
            if (low, high) == (0.0, 1.0):
                wanted = "in 0..1"
            elif value > high:
                wanted = f"at most {high:g}"
            elif above_low:
                wanted = f"above {low:g}"
            else:
                wanted = f"at least {low:g}"
            raise _FieldError(key, f"must be {wanted}, got {value:g}")
        return value

    def required(self, key: str, low: float = -math.inf, above_low: bool = False) -> float:
        if key not in self.doc:
            raise _FieldError(key, "is missing")
        return self.number(key, low=low, above_low=above_low)

    def angle(self, key: str) -> float:
        return math.radians(self.number(key))

    def duration(self) -> float | None:
        """An optional duration: ``None`` lasts for the rest of the run."""
        return self.required("duration", low=0.0, above_low=True) if self.has("duration") else None

    def choice(self, key: str, choices: tuple[str, ...], default: str) -> str:
        self.read.add(key)
        value = self.doc.get(key, default)
        if value not in choices:
            raise _FieldError(key, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def vector(self) -> Vector3:
        """NED components, or a horizontal speed and the direction it flows towards."""
        if self.has("speed") or self.has("towards_deg"):
            for key in ("north", "east"):
                if self.has(key):
                    raise _FieldError(key, "give north/east or speed/towards_deg, not both")
            speed = self.required("speed", low=0.0)
            towards = math.radians(self.required("towards_deg"))
            north, east = speed * math.cos(towards), speed * math.sin(towards)
        else:
            north, east = self.number("north"), self.number("east")
        return (north, east, self.number("down"))

    def done(self) -> None:
        for key in self.doc:
            if key not in self.read:
                raise _FieldError(key, f"is not a field of a {self.kind} event")


def _finite(field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _FieldError(field, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise _FieldError(field, f"must be finite, got {value!r}")
    return float(value)


def _current(e: _Table, t: float, names) -> OceanCurrent:
    return OceanCurrent(t, *e.vector())


def _sinusoid(e: _Table, t: float, names) -> CurrentSinusoid:
    amplitude = e.vector()
    e.read.add("period")
    period = e.doc.get("period")
    if period is None:
        raise _FieldError("period", "is missing")
    axes = ("north", "east", "down")
    if isinstance(period, dict):
        for key in period:
            if key not in axes:
                raise _FieldError(f"period.{key}", "is not an axis (north, east, down)")
        periods = [period.get(axis) for axis in axes]
        fields = [f"period.{axis}" for axis in axes]
    else:
        periods, fields = [period] * 3, ["period"] * 3
    checked = []
    for a, p, f in zip(amplitude, periods, fields, strict=True):
        if p is None:
            if a:
                raise _FieldError(f, "is missing for an axis with an amplitude")
            checked.append(math.inf)
            continue
        p = _finite(f, p)
        if p <= 0.0:
            raise _FieldError(f, f"must be above 0, got {p:g}")
        checked.append(p)
    period3 = (checked[0], checked[1], checked[2])
    return CurrentSinusoid(t, amplitude, period3, e.angle("phase_deg"), e.duration())


def _gust(e: _Table, t: float, names) -> CurrentGust:
    return CurrentGust(t, e.required("duration", low=0.0, above_low=True), *e.vector())


_SCALABLE = ("m11", "m22", "m33", "m44", "d11", "d22", "d33", "d44")


def _parameters(e: _Table, t: float, names) -> ParameterScale:
    e.read.add("scale")
    scale = e.doc.get("scale")
    if not isinstance(scale, dict) or not scale:
        raise _FieldError("scale", f"must be a table like {{ m11 = 1.2 }}, got {scale!r}")
    for key, k in scale.items():
        if key not in _SCALABLE:
            raise _FieldError(f"scale.{key}", f"is not a parameter ({', '.join(_SCALABLE)})")
        if _finite(f"scale.{key}", k) <= 0.0:
            raise _FieldError(f"scale.{key}", f"must be above 0, got {k:g}")
    return ParameterScale(t, tuple((k, float(scale[k])) for k in _SCALABLE if k in scale))


def _displacement(e: _Table, t: float, names) -> Displacement:
    return Displacement(t, e.number("dx"), e.number("dy"), e.number("dz"), e.angle("dpsi_deg"))


def _noise(e: _Table, t: float, names) -> PositionNoise:
    x, y, z = (e.number(k, low=0.0) for k in ("x", "y", "z"))
    return PositionNoise(t, x, y, z, math.radians(e.number("psi_deg", low=0.0)))


def _bias(e: _Table, t: float, names) -> NavBias:
    x, y, z = (e.number(k) for k in ("x", "y", "z"))
    return NavBias(t, x, y, z, e.angle("psi_deg"), e.duration())


def _dropout(e: _Table, t: float, names) -> NavDropout:
    return NavDropout(t, e.duration())


def _thruster(e: _Table, t: float, names: tuple[str, ...] | None) -> ThrusterFault:
    e.read.add("thruster")
    which = e.doc.get("thruster")
    if which is None:
        raise _FieldError("thruster", "is missing")
    if isinstance(which, bool) or not isinstance(which, int | str) or which == "":
        raise _FieldError("thruster", f"must be a thruster name or an index, got {which!r}")
    if isinstance(which, int) and which < 0:
        raise _FieldError("thruster", f"must be an index from 0, got {which}")
    fault = ThrusterFault(t, which, e.number("efficiency", low=0.0, high=1.0), e.duration())
    if names is not None:
        try:
            fault.index_in(names)
        except ValueError as exc:
            raise _FieldError("thruster", str(exc)) from None
    return fault


def _link(e: _Table, t: float, names) -> LinkFault:
    settings = LinkSettings(
        loss=e.number("loss", low=0.0, high=1.0),
        delay=e.number("delay", low=0.0),
        duplicate=e.number("duplicate", low=0.0, high=1.0),
        reorder=e.number("reorder", low=0.0, high=1.0),
    )
    direction = e.choice("direction", get_args(LinkDirection), "both")
    return LinkFault(t, settings, direction, e.duration())  # type: ignore[arg-type]


def _battery_drain(e: _Table, t: float, names) -> BatteryDrain:
    if not e.has("remaining"):
        raise _FieldError("remaining", "is missing (the share of the capacity left, 0..1)")
    return BatteryDrain(t, e.number("remaining", low=0.0, high=1.0))


def _battery_fault(e: _Table, t: float, names) -> BatteryFault:
    drop = e.number("voltage_drop", low=0.0, high=1000.0)
    extra = e.number("extra_current", low=0.0, high=10_000.0)
    if not (drop or extra):
        raise _FieldError("voltage_drop", "give voltage_drop or extra_current above 0")
    return BatteryFault(t, drop, extra, e.duration())


def _leak(e: _Table, t: float, names) -> Leak:
    return Leak(t, e.duration())


def _overheat(e: _Table, t: float, names) -> EnclosureOverheat:
    rise = e.required("rise", low=0.0, above_low=True)
    if rise > HEAT_RISE_MAX_C:
        raise _FieldError("rise", f"must be at most {HEAT_RISE_MAX_C:g} degC, got {rise:g}")
    return EnclosureOverheat(t, rise, e.number("ramp", low=0.0), e.duration())


def _dvl_lock_loss(e: _Table, t: float, names) -> DvlLockLoss:
    return DvlLockLoss(t, e.duration())


def _compass_bias(e: _Table, t: float, names) -> CompassBias:
    x, y, z = (e.number(k, low=-COMPASS_BIAS_MAX_MG, high=COMPASS_BIAS_MAX_MG) for k in "xyz")
    duration = e.duration()
    e.done()  # a misspelt field is named as such, not as a missing bias
    if not (x or y or z):
        raise _FieldError("x", "give x, y or z (mGauss) other than 0")
    return CompassBias(t, x, y, z, duration)


def _gps_loss(e: _Table, t: float, names) -> GpsLoss:
    return GpsLoss(t, e.duration())


def _usbl_outliers(e: _Table, t: float, names) -> UsblOutliers:
    if not e.has("probability"):
        raise _FieldError("probability", "is missing (the share of fixes that are outliers)")
    probability = e.number("probability", low=0.0, high=1.0)
    size = e.required("size", low=0.0, above_low=True) if e.has("size") else None
    return UsblOutliers(t, probability, size, e.duration())


def _usbl_dropout(e: _Table, t: float, names) -> UsblDropout:
    return UsblDropout(t, e.duration())


def _imu_drift(e: _Table, t: float, names) -> ImuBiasDrift:
    gyro = tuple(math.radians(e.number(f"gyro_{k}_deg")) for k in "xyz")
    accel = tuple(e.number(f"accel_{k}") for k in "xyz")
    duration = e.duration()
    e.done()
    if not any(gyro + accel):
        raise _FieldError("gyro_z_deg", "give a gyro_*_deg or accel_* drift other than 0")
    return ImuBiasDrift(t, gyro, accel, duration)  # type: ignore[arg-type]


COMPASS_BIAS_MAX_MG = 2000.0
"""A compass bias step larger than this (four times the earth's field) is a typo."""
HEAT_RISE_MAX_C = 500.0
"""More heat than this in an enclosure is a typo (its electronics are long gone)."""

_PARSERS: dict[str, Callable[[_Table, float, tuple[str, ...] | None], Event]] = {
    "current": _current,
    "current-sinusoid": _sinusoid,
    "current-gust": _gust,
    "parameters": _parameters,
    "displacement": _displacement,
    "nav-noise": _noise,
    "nav-bias": _bias,
    "nav-dropout": _dropout,
    "thruster-fault": _thruster,
    "link": _link,
    "battery-drain": _battery_drain,
    "battery-fault": _battery_fault,
    "leak": _leak,
    "enclosure-overheat": _overheat,
    "dvl-lock-loss": _dvl_lock_loss,
    "compass-bias": _compass_bias,
    "gps-loss": _gps_loss,
    "usbl-outliers": _usbl_outliers,
    "usbl-dropout": _usbl_dropout,
    "imu-bias-drift": _imu_drift,
}
EVENT_TYPES = tuple(_PARSERS)
"""The ``type`` names a scenario file may use."""


EventFieldError = _FieldError
"""A field of one event table that cannot be run: ``.field`` (e.g. ``scale.m11``) and
``.problem``; raised by ``parse_event`` for callers that report lines of their own."""


def parse_event(doc: dict, vehicle: VehicleParams | None = None) -> Event:
    """One event table (a TOML table as a dict), checked as a scenario file's are.

    For files that build scenarios (campaign specs): they name their own lines, so the error is
    an ``EventFieldError`` with the field and the problem, not a ScenarioError.
    """
    names = tuple(t.name for t in vehicle.thrusters) if vehicle else None
    return _event(doc, names)


def _event(doc: dict, names: tuple[str, ...] | None) -> Event:
    kind = doc.get("type")
    if kind is None:
        raise _FieldError("type", f"is missing (one of {', '.join(EVENT_TYPES)})")
    parse = _PARSERS.get(kind) if isinstance(kind, str) else None
    if parse is None:
        raise _FieldError("type", f"unknown event type {kind!r} (one of {', '.join(EVENT_TYPES)})")
    e = _Table(doc, kind)
    t = e.required("at", low=0.0)
    event = parse(e, t, names)
    e.done()
    return event
