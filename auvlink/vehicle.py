"""Vehicle description: the paper's Table 2 plus what a real vehicle also has (thrusters, buoyancy).

A vehicle file is TOML. Every field is checked on load and an error names the field, so a typo
in a vehicle file never turns into a silently different simulation.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from auvlink.files import read_user_text


class VehicleFileError(ValueError):
    """A vehicle file that cannot describe a vehicle; the message names the field."""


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

    def generalised_force(self) -> tuple[float, float, float, float]:
        """Column of the allocation matrix: (X, Y, Z, N) per newton of thrust."""
        if self.vertical:
            return (0.0, 0.0, 1.0, 0.0)
        cx, cy = math.cos(self.angle), math.sin(self.angle)
        return (cx, cy, 0.0, self.x * cy - self.y * cx)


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
        raise VehicleFileError(f"{source}: {exc}") from None


_TOP_KEYS = {"name", "mass", "damping", "thrusters", "thruster", "simulation", "limits"}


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
    _no_extra(thr_doc, {"time_constant", "max_thrust"}, "thruster")
    thrusters = tuple(_thruster(i, t, default_max) for i, t in enumerate(doc.get("thrusters", [])))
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
        source=source,
    )


def _table(doc: dict, key: str) -> dict:
    value = doc.get(key)
    if not isinstance(value, dict):
        raise VehicleFileError(f"missing section [{key}]")
    return value


def _number(table: dict, key: str, section: str, default: float | None = None) -> float:
    if key not in table:
        if default is None:
            raise VehicleFileError(f"{section}.{key} is missing")
        return default
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise VehicleFileError(f"{section}.{key} must be a number, got {value!r}")
    return float(value)


def _no_extra(table: dict, known, section: str) -> None:
    extra = set(table) - set(known)
    if extra:
        raise VehicleFileError(f"unknown field {section}.{sorted(extra)[0]}")


def _thruster(index: int, t: dict, default_max: float) -> Thruster:
    where = f"thrusters[{index}]"
    if not isinstance(t, dict):
        raise VehicleFileError(f"{where} must be a table")
    known = {"name", "x", "y", "angle_deg", "vertical", "max_thrust"}
    extra = set(t) - known
    if extra:
        raise VehicleFileError(f"unknown field {where}.{sorted(extra)[0]}")
    vertical = t.get("vertical", False)
    if not isinstance(vertical, bool):
        raise VehicleFileError(f"{where}.vertical must be true or false")
    max_thrust = _number(t, "max_thrust", where, default=default_max)
    if not max_thrust > 0:
        raise VehicleFileError(f"{where}.max_thrust must be positive")
    return Thruster(
        name=str(t.get("name", f"t{index + 1}")),
        x=_number(t, "x", where),
        y=_number(t, "y", where),
        angle=math.radians(_number(t, "angle_deg", where, default=0.0)),
        vertical=vertical,
        max_thrust=max_thrust,
    )
