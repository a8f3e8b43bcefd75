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
    mission = "spiral"            # "spiral" (default), "eq36" or "survey", see below
    nav = "ideal"                 # "ideal" (default: the true pose) or "sensors" (the
                                  # simulated sensors and the estimator in the loop)
    vehicle = "auv"               # bundled name or a vehicle file
    scenario = "current-0.3"      # optional base scenario: its events, as they are, in every run

    [sensors.usbl]                # nav = "sensors" only: the vehicle's sensors, any field drawn
    noise = { uniform = [0.3, 1.0] }  # (campaign/sensors.py)

    [initial]                     # a displacement at arming: dx, dy, dz (m), dpsi_deg
    dx = { uniform = [-1.0, 1.0] }

    [[event]]                     # an event of a scenario file (sitl/scenario.py) ...
    at = 0.0
    type = "current"
    speed = { uniform = [0.0, 0.3] }  # ... where any field may be drawn
    towards_deg = { uniform = [0.0, 360.0] }
    probability = 0.5             # optional: the event happens in this share of the draws
                                  # ("presence" for usbl-outliers, whose probability is its own)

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
time from its start point, as the paper's own runs do (tools/paper_results.py); ``survey`` is
the lawnmower at 30 m depth of campaign/survey.py, from rest at the surface at the origin.

Navigation: with ``nav = "sensors"`` the runs fly on the autopilot's estimator fed by the
simulated sensors (sitl/closed_loop.py), and the scenario events of the sensors (DVL lock loss,
compass bias, GPS loss, USBL outliers and dropout, IMU bias drift) may be drawn; the events
that act on the ideal fix alone (nav-noise, nav-bias) are refused then.
"""

from __future__ import annotations

import hashlib
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from auvlink.files import read_user_text
from auvlink.toml_lines import TomlLines
from auvlink.vehicle import VehicleFileError, VehicleParams, load_vehicle
from campaign.gains import GainPoint, parse_gains
from campaign.inputs import EventTemplate, Input, parse_events, parse_initial
from campaign.sensors import parse_sensors
from campaign.spec_errors import SpecError, SpecFieldError, name_path
from sitl.closed_loop import IDEAL_FIX_EVENTS as IDEAL_FIX_EVENT_CLASSES
from sitl.scenario import Scenario, ScenarioError, load_scenario

SAMPLINGS = ("random", "lhs", "sobol")
CONTROLLERS = ("ladrc", "pid")
MISSIONS = ("spiral", "eq36", "survey")
NAVS = ("ideal", "sensors")
IDEAL_FIX_EVENTS = ("nav-noise", "nav-bias")
"""Event types that act on the ideal fix alone: refused with nav = "sensors"."""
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
    "nav",
    "sensors",
    "vehicle",
    "scenario",
    "initial",
    "event",
    "gains",
)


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
    nav: str = "ideal"
    sensors: dict = field(default_factory=dict)
    """The [sensors] table: fields of the vehicle's sensors, numbers or Distributions."""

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
    lines = TomlLines(text)
    try:
        return _build(doc, text, source, base_dir)
    except SpecFieldError as p:
        line = lines.find(p.path)
        where = f"{source}:{line}: " if line is not None else f"{source}: "
        raise SpecError(f"{where}{name_path(p.path, doc)}: {p.problem}") from None


def _build(doc: dict, text: str, source: str, base_dir: Path | None) -> CampaignSpec:
    for key in doc:
        if key not in _TOP_LEVEL:
            raise SpecFieldError((key,), f"unknown ({', '.join(_TOP_LEVEL)})")
    default_name = Path(source.removeprefix("bundled:")).name.removesuffix(".toml")
    name = _string(doc, "name", default_name)
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.\-]*", name):
        raise SpecFieldError(
            ("name",), f"must be letters, digits, '-', '_' or '.' (a folder), got {name!r}"
        )
    description = _string(doc, "description", "")
    seed = doc.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecFieldError(("seed",), f"must be an integer >= 0, got {seed!r}")
    draws = doc.get("draws", 1)
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        raise SpecFieldError(("draws",), f"must be an integer >= 1, got {draws!r}")
    sampling = doc.get("sampling", "random")
    if sampling not in SAMPLINGS:
        raise SpecFieldError(
            ("sampling",), f"must be one of {', '.join(SAMPLINGS)}, got {sampling!r}"
        )
    controllers = doc.get("controllers", list(CONTROLLERS))
    if (
        not isinstance(controllers, list)
        or not controllers
        or any(c not in CONTROLLERS for c in controllers)
        or len(set(controllers)) != len(controllers)
    ):
        raise SpecFieldError(
            ("controllers",), f"must be a list of distinct ladrc, pid, got {controllers!r}"
        )
    duration = doc.get("duration", 600.0)
    if isinstance(duration, bool) or not isinstance(duration, int | float):
        raise SpecFieldError(("duration",), f"must be a number of seconds, got {duration!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise SpecFieldError(("duration",), f"must be above 0 s, got {duration!r}")
    mission = doc.get("mission", "spiral")
    if mission not in MISSIONS:
        raise SpecFieldError(("mission",), f"must be one of {', '.join(MISSIONS)}, got {mission!r}")
    nav = doc.get("nav", "ideal")
    if nav not in NAVS:
        raise SpecFieldError(("nav",), f"must be one of {', '.join(NAVS)}, got {nav!r}")
    if "sensors" in doc and nav != "sensors":
        raise SpecFieldError(("sensors",), 'draws the sensors: it needs nav = "sensors"')
    vehicle_name = _string(doc, "vehicle", "auv")
    try:
        vehicle = load_vehicle(_beside(vehicle_name, base_dir))
    except (VehicleFileError, OSError) as exc:
        raise SpecFieldError(("vehicle",), str(exc)) from None
    base = None
    if "scenario" in doc:
        scenario_name = _string(doc, "scenario", "")
        try:
            base = load_scenario(_beside(scenario_name, base_dir), vehicle)
        except ScenarioError as exc:
            raise SpecFieldError(("scenario",), str(exc)) from None
    inputs: list[Input] = []
    initial = parse_initial(doc.get("initial", {}), inputs)
    events = parse_events(doc.get("event", []), vehicle, inputs)
    sensors = {}
    if nav == "sensors":
        _ideal_fix_refused(events, base)
        vehicle_text = _vehicle_text(_beside(vehicle_name, base_dir))
        sensors = parse_sensors(doc.get("sensors", {}), vehicle_text, inputs)
    gain_points = parse_gains(doc.get("gains", {}))
    runs = draws * len(gain_points) * len(controllers)
    if runs > MAX_RUNS:
        raise SpecFieldError(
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
        nav=nav,
        sensors=sensors,
    )


def _ideal_fix_refused(events: list[EventTemplate], base: Scenario | None) -> None:
    """With the sensors, no event may act on the ideal fix alone (its effect would be none)."""
    for e in events:
        if e.kind in IDEAL_FIX_EVENTS:
            raise SpecFieldError(
                ("event", e.number, "type"),
                f'{e.kind} acts on the ideal fix only; with nav = "sensors" draw the sensors\' '
                "noise ([sensors]) and faults instead",
            )
    for event in base.events if base is not None else ():
        if isinstance(event, IDEAL_FIX_EVENT_CLASSES):
            raise SpecFieldError(
                ("scenario",),
                f"its {type(event).__name__} at {event.t:g} s acts on the ideal fix only "
                '(nav = "sensors")',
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
        raise SpecFieldError((key,), f"must be a non-empty string, got {value!r}")
    return value
