"""Campaign specs: what to fly, how many times, with what drawn and what swept.

A spec is TOML. Every field is checked on load and an error names the file, the line and the
field, as scenario files do, so a typo never becomes a thousand runs of another experiment::

    name = "current-sweep"        # optional, default: the file's stem (the output folder)
    description = "..."           # optional
    seed = 1                      # the campaign seed: every draw's values and run seeds follow
    draws = 200                   # draws of the random inputs (each flown by every controller
                                  # at every gain point)
    sampling = "lhs"              # "random" (default), "lhs" (Latin hypercube) or "sobol"
    controllers = ["ladrc", "pid"]  # default both, flown paired on the same draws
    duration = 400.0              # simulated seconds per run
    mission = "spiral"            # "spiral" (default) or "eq36", see below
    vehicle = "auv"               # bundled name or a vehicle file
    scenario = "current-0.3"      # optional base scenario: its events, as they are, in every run

    [initial]                     # a displacement at arming: dx, dy, dz (m), dpsi_deg
    dx = { uniform = [-1.0, 1.0] }

    [[event]]                     # an event of a scenario file (sitl/scenario.py) ...
    at = 0.0
    type = "current"
    speed = { uniform = [0.0, 0.3] }  # ... where any field may be drawn
    towards_deg = { uniform = [0.0, 360.0] }
    probability = 0.5             # optional: the event happens in this share of the draws

    [gains.all]                   # a grid: every list is swept, the product of all of them
    wc = [1.0, 2.0, 4.0]          # rad/s, closed-loop bandwidth
    w0 = [5.0, 10.0, 20.0]        # rad/s, observer bandwidth
    [gains.z]                     # per axis (x, y, z, psi) too; b0 per axis, or b0_scale on
    b0_scale = [0.8, 1.0]         # the nominal 1/m (also under "all")

Distributions: ``{ uniform = [low, high] }``, ``{ normal = [mean, sd] }`` (optionally with
``min`` and ``max``: truncated there), ``{ loguniform = [low, high] }`` (low > 0) and
``{ choice = [a, b, ...] }`` (numbers or strings, equally likely). A field's draws are checked
at the ends of its range (and every choice) when the spec loads, so a range that leaves the
field's valid values is refused then, not a thousand times later.

Missions: ``spiral`` is the paper's spiral (eq. 36) as the MAVLink mission ``groundstation
spiral`` uploads, flown by the autopilot's guidance from rest at the origin, as the processes
fly it (``campaign run --stack`` re-flies runs so); ``eq36`` tracks eq. 36 as a function of
time from its start point, as the paper's own runs do (tools/paper_results.py).
"""

from __future__ import annotations

import hashlib
import itertools
import math
import re
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from autopilot.core.defaults import AXES
from auvlink.files import read_user_text
from auvlink.vehicle import VehicleFileError, VehicleParams, load_vehicle
from sitl.scenario import (
    EVENT_TYPES,
    EventFieldError,
    Scenario,
    ScenarioError,
    load_scenario,
    parse_event,
)

SAMPLINGS = ("random", "lhs", "sobol")
CONTROLLERS = ("ladrc", "pid")
MISSIONS = ("spiral", "eq36")
DISTRIBUTIONS = ("uniform", "normal", "loguniform", "choice")
GAIN_KEYS = ("wc", "w0", "b0", "b0_scale")
INITIAL_KEYS = ("dx", "dy", "dz", "dpsi_deg")
MAX_RUNS = 10_000_000
"""More runs than this is a typo (a grid too fine), not a campaign."""

_TOP_LEVEL = (
    "name",
    "description",
    "seed",
    "draws",
    "sampling",
    "controllers",
    "duration",
    "mission",
    "vehicle",
    "scenario",
    "initial",
    "event",
    "gains",
)


class SpecError(ValueError):
    """A campaign spec that cannot be run; the message names the line and the field."""


@dataclass(frozen=True)
class Distribution:
    """One drawn input: its kind, its parameters, and where it is in the spec."""

    kind: str
    params: tuple
    low: float = -math.inf
    """Truncation of a normal (``min``), else -inf."""
    high: float = math.inf

    def probes(self) -> tuple:
        """Values a draw can take at its extremes (all the choices): what the spec check tries."""
        if self.kind in ("uniform", "loguniform"):
            return self.params
        if self.kind == "normal":
            ends = tuple(v for v in (self.low, self.high) if math.isfinite(v))
            return (self.params[0], *ends)
        return self.params

    def describe(self) -> str:
        inner = ", ".join(repr(p) if isinstance(p, str) else f"{p:g}" for p in self.params)
        return f"{self.kind} [{inner}]"


@dataclass(frozen=True)
class Input:
    """A random dimension of the campaign: a drawn field, or an event's presence.

    ``path`` locates it in the spec document (``("event", 2, "scale", "m11")``, events from 1);
    ``name`` is how tables and reports call it (``event2.parameters.scale.m11``).
    """

    name: str
    path: tuple
    distribution: Distribution | None
    """None for an event's presence (drawn against its probability)."""
    probability: float = 1.0


@dataclass(frozen=True)
class EventTemplate:
    """An [[event]] table of the spec: fixed fields as they are, drawn ones as Distributions."""

    number: int
    kind: str
    table: dict
    probability: float = 1.0


@dataclass(frozen=True)
class GainPoint:
    """One point of the gain grid: per axis, the values that replace the nominal ones."""

    index: int
    values: tuple[tuple[str, str, float], ...]
    """(axis, key, value) with key wc, w0, b0 or b0_scale; empty: the nominal gains."""

    def as_dict(self) -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {}
        for axis, key, value in self.values:
            out.setdefault(axis, {})[key] = value
        return out

    def label(self) -> str:
        return " ".join(f"{a}.{k}={v:g}" for a, k, v in self.values) or "nominal"


@dataclass(frozen=True)
class CampaignSpec:
    """A checked campaign spec."""

    name: str
    description: str
    seed: int
    draws: int
    sampling: str
    controllers: tuple[str, ...]
    duration: float
    mission: str
    vehicle_name: str
    vehicle: VehicleParams = field(repr=False)
    base: Scenario | None
    initial: dict
    """Displacement fields at arming (numbers or Distributions); empty: none."""
    events: tuple[EventTemplate, ...]
    inputs: tuple[Input, ...]
    gain_points: tuple[GainPoint, ...]
    source: str
    text: str = field(repr=False)
    digest: str = ""
    """SHA-256 of everything the results depend on: the spec, its base scenario and vehicle."""

    @property
    def runs(self) -> int:
        return self.draws * len(self.gain_points) * len(self.controllers)

    @property
    def swept_axes(self) -> tuple[tuple[str, str], ...]:
        """(axis, key) pairs that vary across the gain grid."""
        seen: dict[tuple[str, str], set] = {}
        for p in self.gain_points:
            for a, k, v in p.values:
                seen.setdefault((a, k), set()).add(v)
        return tuple(ak for ak, vs in seen.items() if len(vs) > 1)


def bundled_specs() -> tuple[str, ...]:
    """Names of the campaign specs shipped in campaign/specs."""
    folder = resources.files("campaign") / "specs"
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


def load_spec(name_or_path: str | Path) -> CampaignSpec:
    """A bundled spec by name (``paper-robustness-mc``) or a spec file by path."""
    text_name = str(name_or_path)
    if text_name in bundled_specs():
        ref = resources.files("campaign") / "specs" / f"{text_name}.toml"
        return parse_spec(ref.read_text(), f"bundled:{text_name}")
    path = Path(name_or_path)
    if not path.is_file():
        raise SpecError(
            f"no campaign spec '{text_name}': not a bundled name "
            f"({', '.join(bundled_specs())}) nor a file"
        )
    return parse_spec(read_user_text(path, SpecError), str(path), base_dir=path.parent)


def parse_spec(text: str, source: str = "<string>", base_dir: Path | None = None) -> CampaignSpec:
    """Parse spec TOML text; raise SpecError naming the line and the field.

    A base scenario or vehicle given as a relative path is looked for beside the spec
    (``base_dir``), then in the working directory.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{source}: not valid TOML: {exc}") from None
    lines = _Lines(text)
    try:
        return _build(doc, text, source, base_dir)
    except _SpecFieldError as p:
        line = lines.find(p.path)
        where = f"{source}:{line}: " if line is not None else f"{source}: "
        raise SpecError(f"{where}{_name_path(p.path, doc)}: {p.problem}") from None


class _SpecFieldError(Exception):
    def __init__(self, path: tuple, problem: str) -> None:
        super().__init__(problem)
        self.path = path
        self.problem = problem


def _name_path(path: tuple, doc: dict) -> str:
    """How a message names a place: ``field seed``, ``event 2 (current), field speed``."""
    if path and path[0] == "event" and len(path) > 1 and isinstance(path[1], int):
        n = path[1]
        events = doc.get("event")
        kind = None
        if isinstance(events, list) and 0 < n <= len(events) and isinstance(events[n - 1], dict):
            kind = events[n - 1].get("type")
        what = f"event {n}" + (f" ({kind})" if isinstance(kind, str) else "")
        rest = ".".join(str(p) for p in path[2:])
        return f"{what}, field {rest}" if rest else what
    return "field " + ".".join(str(p) for p in path)


class _Lines:
    """Line numbers for messages: tomllib gives none, so the text is read for every key's line.

    Each ``key = ...`` line is recorded under its full path (table headers, ``[[event]]``
    counted from 1, dotted keys); a field inside an inline table has its key's line.
    """

    _HEADER = re.compile(r"^[ \t]*(\[\[?)[ \t]*([^\]]+?)[ \t]*\]\]?")
    _KEY = re.compile(r"^[ \t]*((?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*')(?:[ \t]*\.[ \t]*"
                      r"(?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*'))*)[ \t]*=")  # fmt: skip

    def __init__(self, text: str) -> None:
        self.where: dict[tuple, int] = {}
        counts: dict[tuple, int] = {}
        table: tuple = ()
        for i, line in enumerate(text.splitlines(), start=1):
            m = self._HEADER.match(line)
            if m:
                keys = list(_split_key(m.group(2)))
                prefix: list = []
                for k in keys[:-1]:  # [event.scale]: a table of the last [[event]]
                    prefix.append(k)
                    if tuple(prefix) in counts:
                        prefix.append(counts[tuple(prefix)])
                whole = (*prefix, keys[-1])
                if m.group(1) == "[[":
                    counts[whole] = counts.get(whole, 0) + 1
                    table = (*whole, counts[whole])
                else:
                    table = whole
                self.where.setdefault(table, i)
                continue
            m = self._KEY.match(line)
            if m:
                self.where.setdefault((*table, *_split_key(m.group(1))), i)

    def find(self, path: tuple) -> int | None:
        """The line of ``path``, else of its nearest enclosing key or table."""
        for n in range(len(path), 0, -1):
            line = self.where.get(tuple(path[:n]))
            if line is not None:
                return line
        return None


def _split_key(key: str) -> Iterator[str]:
    for part in re.findall(r"\"[^\"]*\"|'[^']*'|[^.\s]+", key):
        yield part.strip("\"'")


def _build(doc: dict, text: str, source: str, base_dir: Path | None) -> CampaignSpec:
    for key in doc:
        if key not in _TOP_LEVEL:
            raise _SpecFieldError((key,), f"unknown ({', '.join(_TOP_LEVEL)})")
    default_name = Path(source.removeprefix("bundled:")).name.removesuffix(".toml")
    name = _string(doc, "name", default_name)
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.\-]*", name):
        raise _SpecFieldError(
            ("name",), f"must be letters, digits, '-', '_' or '.' (a folder), got {name!r}"
        )
    description = _string(doc, "description", "")
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _SpecFieldError(("seed",), f"must be an integer >= 0, got {seed!r}")
    draws = doc.get("draws", 1)
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        raise _SpecFieldError(("draws",), f"must be an integer >= 1, got {draws!r}")
    sampling = doc.get("sampling", "random")
    if sampling not in SAMPLINGS:
        raise _SpecFieldError(
            ("sampling",), f"must be one of {', '.join(SAMPLINGS)}, got {sampling!r}"
        )
    controllers = doc.get("controllers", list(CONTROLLERS))
    if (
        not isinstance(controllers, list)
        or not controllers
        or any(c not in CONTROLLERS for c in controllers)
        or len(set(controllers)) != len(controllers)
    ):
        raise _SpecFieldError(
            ("controllers",), f"must be a list of distinct ladrc, pid, got {controllers!r}"
        )
    duration = doc.get("duration", 600.0)
    if isinstance(duration, bool) or not isinstance(duration, int | float):
        raise _SpecFieldError(("duration",), f"must be a number of seconds, got {duration!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise _SpecFieldError(("duration",), f"must be above 0 s, got {duration!r}")
    mission = doc.get("mission", "spiral")
    if mission not in MISSIONS:
        raise _SpecFieldError(
            ("mission",), f"must be one of {', '.join(MISSIONS)}, got {mission!r}"
        )
    vehicle_name = _string(doc, "vehicle", "auv")
    try:
        vehicle = load_vehicle(_beside(vehicle_name, base_dir))
    except (VehicleFileError, OSError) as exc:
        raise _SpecFieldError(("vehicle",), str(exc)) from None
    base = None
    if "scenario" in doc:
        scenario_name = _string(doc, "scenario", "")
        try:
            base = load_scenario(_beside(scenario_name, base_dir), vehicle)
        except ScenarioError as exc:
            raise _SpecFieldError(("scenario",), str(exc)) from None
    inputs: list[Input] = []
    initial = _initial(doc.get("initial", {}), inputs)
    events = _events(doc.get("event", []), vehicle, inputs)
    gain_points = _gains(doc.get("gains", {}))
    runs = draws * len(gain_points) * len(controllers)
    if runs > MAX_RUNS:
        raise _SpecFieldError(
            ("draws",), f"{runs} runs is more than {MAX_RUNS}: fewer draws or points"
        )
    digest = hashlib.sha256()
    for part in (text, base.text if base else "", vehicle_name, _vehicle_text(vehicle_name)):
        digest.update(part.encode())
        digest.update(b"\0")
    return CampaignSpec(
        name=name,
        description=description,
        seed=seed,
        draws=draws,
        sampling=sampling,
        controllers=tuple(controllers),
        duration=float(duration),
        mission=mission,
        vehicle_name=vehicle_name,
        vehicle=vehicle,
        base=base,
        initial=initial,
        events=tuple(events),
        inputs=tuple(inputs),
        gain_points=gain_points,
        source=source,
        text=text,
        digest=digest.hexdigest(),
    )


def _vehicle_text(name: str) -> str:
    """The vehicle file's text, for the digest (a bundled name stands for its file)."""
    bundled = resources.files("auvlink") / "vehicles" / f"{name}.toml"
    if bundled.is_file():
        return bundled.read_text()
    path = Path(name)
    return path.read_text() if path.is_file() else ""


def _beside(name: str, base_dir: Path | None) -> str:
    """A relative file name beside the spec if it is there, else as given (a bundled name)."""
    if base_dir is not None and (base_dir / name).is_file():
        return str(base_dir / name)
    return name


def _string(doc: dict, key: str, default: str) -> str:
    value = doc.get(key, default)
    if not isinstance(value, str) or (key != "description" and not value):
        raise _SpecFieldError((key,), f"must be a non-empty string, got {value!r}")
    return value


def _distribution(path: tuple, value: dict) -> Distribution:
    """An inline table that names a distribution, checked."""
    kinds = [k for k in value if k in DISTRIBUTIONS]
    if len(kinds) != 1:
        raise _SpecFieldError(
            path, f"give one distribution of {', '.join(DISTRIBUTIONS)}, not {kinds}"
        )
    kind = kinds[0]
    allowed = {kind, "min", "max"} if kind == "normal" else {kind}
    for key in value:
        if key not in allowed:
            raise _SpecFieldError((*path, key), f"is not a field of a {kind} distribution")
    params = value[kind]
    where = (*path, kind)
    if not isinstance(params, list):
        raise _SpecFieldError(where, f"must be a list, got {params!r}")
    if kind == "choice":
        if not params or not all(
            isinstance(p, str) or (isinstance(p, int | float) and not isinstance(p, bool))
            for p in params
        ):
            raise _SpecFieldError(
                where, f"must be a non-empty list of numbers or strings, got {params!r}"
            )
        return Distribution(kind, tuple(params))
    if len(params) != 2 or not all(
        isinstance(p, int | float) and not isinstance(p, bool) and math.isfinite(p) for p in params
    ):
        raise _SpecFieldError(where, f"must be two finite numbers, got {params!r}")
    a, b = float(params[0]), float(params[1])
    if kind == "uniform" and not a < b:
        raise _SpecFieldError(where, f"needs low < high, got [{a:g}, {b:g}]")
    if kind == "loguniform" and not 0 < a < b:
        raise _SpecFieldError(where, f"needs 0 < low < high, got [{a:g}, {b:g}]")
    if kind == "normal":
        if not b > 0:
            raise _SpecFieldError(where, f"needs a standard deviation above 0, got {b:g}")
        low, high = value.get("min", -math.inf), value.get("max", math.inf)
        for key, bound in (("min", low), ("max", high)):
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise _SpecFieldError((*path, key), f"must be a number, got {bound!r}")
        if not low < high:
            raise _SpecFieldError((*path, "max"), f"must be above min, got {high:g} <= {low:g}")
        if not low <= a <= high:
            raise _SpecFieldError(
                (*path, kind), f"mean {a:g} is outside [min, max] [{low:g}, {high:g}]"
            )
        return Distribution(kind, (a, b), float(low), float(high))
    return Distribution(kind, (a, b))


def _walk(value: Any, path: tuple) -> Iterator[tuple[tuple, Distribution]]:
    """Every distribution inside a field's value, with its path, in the document's order."""
    if isinstance(value, dict):
        if any(k in DISTRIBUTIONS for k in value):
            yield path, _distribution(path, value)
            return
        for key, inner in value.items():
            yield from _walk(inner, (*path, key))


def substitute(value: Any, values: dict[tuple, Any], path: tuple) -> Any:
    """``value`` with every distribution replaced by ``values[its path]``."""
    if isinstance(value, dict):
        if any(k in DISTRIBUTIONS for k in value):
            return values[path]
        return {k: substitute(v, values, (*path, k)) for k, v in value.items()}
    return value


def _initial(table: Any, inputs: list[Input]) -> dict:
    if not isinstance(table, dict):
        raise _SpecFieldError(
            ("initial",), "must be a table like [initial] with dx, dy, dz, dpsi_deg"
        )
    for key, value in table.items():
        if key not in INITIAL_KEYS:
            raise _SpecFieldError(("initial", key), f"is not an offset ({', '.join(INITIAL_KEYS)})")
        found = list(_walk(value, ("initial", key)))
        if found:
            path, dist = found[0]
            if dist.kind == "choice" and any(isinstance(p, str) for p in dist.params):
                raise _SpecFieldError(path, "must draw numbers")
            inputs.append(Input(".".join(path), path, dist))
        elif (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise _SpecFieldError(
                ("initial", key), f"must be a number or a distribution, got {value!r}"
            )
    return dict(table)


def _events(tables: Any, vehicle: VehicleParams, inputs: list[Input]) -> list[EventTemplate]:
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise _SpecFieldError(("event",), "events must be [[event]] tables")
    out = []
    for n, raw in enumerate(tables, start=1):
        table = dict(raw)
        kind = table.get("type")
        if not isinstance(kind, str) or kind not in EVENT_TYPES:
            raise _SpecFieldError(
                ("event", n, "type"),
                f"must be one of {', '.join(EVENT_TYPES)}, got {kind!r}",
            )
        probability = table.pop("probability", 1.0)
        if (
            isinstance(probability, bool)
            or not isinstance(probability, int | float)
            or not 0.0 < probability <= 1.0
        ):
            raise _SpecFieldError(
                ("event", n, "probability"), f"must be in (0, 1], got {probability!r}"
            )
        label = f"event{n}.{kind}"
        if probability < 1.0:
            inputs.append(
                Input(f"{label}.present", ("event", n, "probability"), None, float(probability))
            )
        drawn = []
        for key, value in table.items():
            for path, dist in _walk(value, ("event", n, key)):
                drawn.append((path, dist))
                inputs.append(Input(f"{label}." + ".".join(str(p) for p in path[2:]), path, dist))
        _check_event(n, table, drawn, vehicle)
        out.append(EventTemplate(n, kind, table, float(probability)))
    return out


def _check_event(
    n: int, table: dict, drawn: list[tuple[tuple, Distribution]], vehicle: VehicleParams
) -> None:
    """Parse the event with each drawn field at each of its extremes, the others at their
    first: every value a draw can reach at the ends of its range must make a valid event."""
    first = {path: dist.probes()[0] for path, dist in drawn}
    by_path = dict(drawn)
    trials = [first] + [
        {**first, path: probe} for path, dist in drawn for probe in dist.probes()[1:]
    ]
    for values in trials:
        concrete = {k: substitute(v, values, ("event", n, k)) for k, v in table.items()}
        try:
            parse_event(concrete, vehicle)
        except EventFieldError as exc:
            field_path = ("event", n, *exc.field.split("."))
            dist = by_path.get(field_path)
            if dist is None:
                raise _SpecFieldError(field_path, exc.problem) from None
            at = values[field_path]
            shown = repr(at) if isinstance(at, str) else f"{at:g}"
            raise _SpecFieldError(
                field_path, f"{exc.problem} (a draw of {dist.describe()} reaches {shown})"
            ) from None


def _gains(doc: Any) -> tuple[GainPoint, ...]:
    """The grid of gain points: the product of every list in [gains.AXIS] tables."""
    if not isinstance(doc, dict):
        raise _SpecFieldError(("gains",), "must be tables like [gains.all] or [gains.x]")
    axes_known = ("all", *AXES)
    dims: list[tuple[str, str, list[float]]] = []
    for axis, table in doc.items():
        if axis not in axes_known:
            raise _SpecFieldError(("gains", axis), f"is not an axis ({', '.join(axes_known)})")
        if not isinstance(table, dict):
            raise _SpecFieldError(("gains", axis), "must be a table like { wc = [1.0, 2.0] }")
        for key, value in table.items():
            path = ("gains", axis, key)
            if key not in GAIN_KEYS:
                raise _SpecFieldError(path, f"is not a gain ({', '.join(GAIN_KEYS)})")
            if axis == "all" and key == "b0":
                raise _SpecFieldError(path, "b0 differs per axis (1/m): give b0_scale under all")
            values = value if isinstance(value, list) else [value]
            if not values:
                raise _SpecFieldError(path, "must list at least one value")
            for v in values:
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise _SpecFieldError(path, f"must be a number or a list of numbers, got {v!r}")
                if not (math.isfinite(v) and v > 0):
                    raise _SpecFieldError(path, f"must be above 0, got {v!r}")
            if len(set(values)) != len(values):
                raise _SpecFieldError(path, f"lists a value twice: {values}")
            dims.append((axis, key, [float(v) for v in values]))
    overlap = _overlapping(dims)
    if overlap:
        raise _SpecFieldError(("gains", overlap[0], overlap[1]), "is also given under gains.all")
    points = []
    for index, combo in enumerate(itertools.product(*(d[2] for d in dims))):
        values = tuple((axis, key, v) for (axis, key, _), v in zip(dims, combo, strict=True))
        points.append(GainPoint(index, values))
    return tuple(points)


def _overlapping(dims: list[tuple[str, str, list[float]]]) -> tuple[str, str] | None:
    shared = {key for axis, key, _ in dims if axis == "all"}
    for axis, key, _ in dims:
        if axis != "all" and (key in shared or (key == "b0" and "b0_scale" in shared)):
            return axis, key
    for axis in AXES:
        keys = {key for a, key, _ in dims if a == axis}
        if {"b0", "b0_scale"} <= keys:
            return axis, "b0_scale"
    return None
