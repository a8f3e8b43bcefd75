"""Every bundled scenario flown by the real processes in lockstep, with LADRC and PID: one table.

For each scenario in sitl/scenarios (all but `example`, which documents the event types) and
each controller, starts `groundstation record`, `sitl --lockstep --scenario NAME` and
`autopilot --controller X`, flies the paper's spiral with `groundstation spiral --run` down to
a depth that leaves MARGIN_S seconds of flight after the scenario's last event (650 m for
`paper-robustness`), stops the processes, and reviews the log (out/scenarios/NAME-X/).

The figures are defined in DEFINITIONS (below, and at the head of the report).

For `paper-robustness` it also checks the issue's targets: back within 5 cm of the path (the
3-D position error) within 30 s after the 15 m heave displacement, against the shortest time
the bundled vehicle's vertical thrust allows; and RMS below 1 cm during the noise segment
(x, and the 3-D position error). The table goes to the terminal, DOCS and OUT/results.md;
the exit code is 1 if a run did not complete or its log lost messages.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auvlink.metrics import settling_time
from auvlink.processes import Flight, fly_spiral
from auvlink.vehicle import VehicleParams, load_vehicle
from groundstation.logreview.reader import LogData, LogError, Series, read_log
from groundstation.logreview.summary import (
    AXES,
    SUMMARY_TOPICS,
    axis_error,
    effort,
    error_series,
)
from sitl.events import Displacement, ParameterScale, PositionNoise, disturbing_event
from sitl.scenario import Scenario, ScenarioError, bundled_scenarios, load_scenario
from tools.paper_results import TOL

OUT = Path("out/scenarios")
DOCS = Path("docs/scenario-results.md")
SKIP = ("example",)
CONTROLLERS = ("ladrc", "pid")
MARGIN_S = 150.0
"""Seconds of spiral after the scenario's last event (500 s + 150 s: the paper's 650 m)."""
DESCENT_RATE = 1.0
"""m/s: the spiral's descent rate (`groundstation spiral` default)."""
WALL_TIMEOUT_S = 120.0
"""A run is stopped, as not completed, after this plus its simulated seconds of wall time
(real time: lockstep runs 3-30x faster, a latched failsafe holds the vehicle for ever)."""
BAND = dict(zip(AXES, TOL, strict=True))
"""Recovery band per axis: 5 cm, 0.01 rad for yaw (the paper tools' settling band)."""
PAPER = "paper-robustness"
TARGET_RECOVERY_S = 30.0
TARGET_BAND_M = 0.05
TARGET_NOISE_RMS_M = 0.01

DEFINITIONS = """\
Errors are setpoint - truth (`control/setpoint` against `sim/truth`, matched by simulation
time), counted while armed, as `groundstation log summary` counts them.

- **RMS, max**: over the whole armed flight, per axis (x, y, z in mm; psi in mrad).
- **Event**: the scenario's disturbing event, its latest one other than measurement noise
  (noise never ends, so there is nothing to recover from); its time counts from arming.
- **Recovery**: the time from that event until the axis' error enters the band (5 cm; 0.01 rad
  for yaw) and stays in it to the end of the steady descent (where the spiral's final
  slow-down begins: a commanded manoeuvre, not part of the disturbance); 0 if it never left
  the band, "never" if it is still outside then. For an event at 0 s this is the settling
  after arming, the transit to the spiral and the start of the descent included.
- **Saturated**: simulated seconds with a thruster command at its limit (`control/command`).
- **Lost**: per topic, messages that sitl and autopilot say they published (their exit lines,
  `published <topic> <n>, ...`) minus the messages in the log; the recorder starts before the
  first of them and stops after the last, and the processes stop between turns (a message
  sent is a message counted), so the two must agree exactly ("none")."""


def table_scenarios() -> list[str]:
    """The bundled scenarios the table runs: every file in sitl/scenarios but SKIP."""
    return [name for name in bundled_scenarios() if name not in SKIP]


def spiral_depth(scenario: Scenario, margin: float = MARGIN_S) -> float:
    """A spiral depth (m) whose descent lasts ``margin`` seconds past the last event."""
    last = max((e.t for e in scenario.events), default=0.0)
    return DESCENT_RATE * (last + margin)


def lost_messages(published: dict[str, int], logged: dict[str, int]) -> list[tuple[str, int, int]]:
    """Topics whose count in the log is not what was published: (topic, published, logged).

    Empty means nothing was lost (nor invented). A topic missing on either side counts 0.
    """
    return [
        (topic, published.get(topic, 0), logged.get(topic, 0))
        for topic in sorted(published.keys() | logged.keys())
        if published.get(topic, 0) != logged.get(topic, 0)
    ]


def logged_counts(log: LogData) -> dict[str, int]:
    """Messages per topic (``sim/truth``, ...) in a log of one vehicle."""
    return {s.topic: len(s) for s in log.series.values()}


def heave_recovery_bound(
    vehicle: VehicleParams, dz: float, ref_rate: float, band: float, dt: float = 1e-3
) -> float:
    """The shortest time in which the vehicle's vertical thrusters can bring it back within
    ``band`` of a reference descending at ``ref_rate`` (m/s), after being displaced ``dz`` (m,
    down positive) while it followed that reference.

    Time-optimal control of one axis with a force limit is bang-bang: full vertical thrust
    towards the reference, then full thrust the other way so as to arrive at the edge of the
    band at the reference's speed. Heave: m33 dw/dt = Z - d33(|w|) w (still water, neutral
    buoyancy). The thrusters' lag and any controller margin only add to this.
    """
    z_max = sum(t.max_thrust for t in vehicle.thrusters if t.vertical)
    if abs(dz) <= band:
        return 0.0
    if not math.isfinite(z_max):
        return 0.0
    s = 1.0 if dz > 0 else -1.0

    def accel(w: float, force: float) -> float:
        return (force - vehicle.d33.at(w) * w) / vehicle.m33

    def arrive(t_switch: float) -> tuple[float, float]:
        """Error left (towards dz's side) when the speed is matched, and the time taken."""
        e, w, t = dz, ref_rate, 0.0
        while t < t_switch:
            w += accel(w, -s * z_max) * dt
            e += (w - ref_rate) * dt
            t += dt
        while s * (w - ref_rate) < 0.0:
            w += accel(w, s * z_max) * dt
            e += (w - ref_rate) * dt
            t += dt
        return s * e, t

    low, high = 0.0, 1.0
    while arrive(high)[0] > band:
        high *= 2.0
    for _ in range(40):
        mid = 0.5 * (low + high)
        if arrive(mid)[0] > band:
            low = mid
        else:
            high = mid
    return arrive(high)[1]


def descent_end(setpoint: Series) -> float:
    """When the spiral's final slow-down begins: the last setpoint whose speed is within 1 %
    of the cruise speed (the median over the flight); the last setpoint if none is."""
    speed = np.sqrt(setpoint.col("vx") ** 2 + setpoint.col("vy") ** 2 + setpoint.col("vz") ** 2)
    cruise = float(np.nanmedian(speed)) if len(setpoint) else math.nan
    at_cruise = np.flatnonzero(speed >= 0.99 * cruise) if cruise > 0 else np.zeros(0, int)
    if at_cruise.size == 0:
        return float(setpoint.t[-1]) if len(setpoint) else math.nan
    return float(setpoint.t[at_cruise[-1]])


def plant_at(scenario: Scenario, t: float, vehicle: VehicleParams) -> VehicleParams:
    """The plant the simulator runs at scenario time ``t``: the parameter events applied."""
    for e in scenario.events:
        if isinstance(e, ParameterScale) and e.t <= t:
            vehicle = vehicle.scaled(**dict(e.factors))
    return vehicle


@dataclass
class Review:
    """What one run's log says, in the table's terms (see DEFINITIONS)."""

    scenario: str
    controller: str
    completed: bool
    log: Path
    published: dict[str, int]
    """Messages per topic that sitl and autopilot said they published."""
    wall_s: float = math.nan
    duration_s: float = math.nan
    messages: int = 0
    rms: dict[str, float] = field(default_factory=dict)
    max: dict[str, float] = field(default_factory=dict)
    event: str = ""
    event_t: float = math.nan
    """Simulation time of the disturbing event."""
    recovery: dict[str, float] = field(default_factory=dict)
    recovery_3d: float = math.nan
    """Recovery of the 3-D position error into TARGET_BAND_M."""
    saturated_s: float = math.nan
    lost: list[tuple[str, int, int]] = field(default_factory=list)
    armed_t: float = math.nan
    """Simulation time of the first armed sample: scenario time 0."""
    descent_end_t: float = math.nan
    """Simulation time at which the spiral's final slow-down begins (see descent_end)."""
    noise_t: float = math.nan
    noise_rms_x: float = math.nan
    noise_rms_3d: float = math.nan
    recovery_bound_s: float = math.nan
    """For a heave displacement: the shortest recovery the vertical thrust allows."""
    problems: list[str] = field(default_factory=list)


def review_log(
    path: Path, scenario: Scenario, controller: str, published: dict[str, int]
) -> Review:
    """Read a run's log and compute the table's figures (completed is left True)."""
    review = Review(scenario.name, controller, True, path, published)
    try:
        log = read_log(path, SUMMARY_TOPICS)
    except LogError as exc:
        review.problems.append(str(exc))
        review.lost = lost_messages(published, {})
        return review
    review.problems += log.problems
    review.messages = log.message_count
    review.lost = lost_messages(published, logged_counts(log))
    used = effort(log.topic("control/command"))
    if used is not None:
        review.saturated_s = used.saturated_s
    series = error_series(log, "control/setpoint", "sim/truth")
    if series is None or series[0].size == 0:
        review.problems.append("no armed tracking samples (setpoint and truth)")
        return review
    t, errors = series
    review.duration_s = float(t[-1] - t[0])
    for axis in AXES:
        ok = np.isfinite(errors[axis])
        stats = axis_error(axis, t[ok], errors[axis][ok])
        review.rms[axis], review.max[axis] = stats.rms, stats.max
    position = np.sqrt(errors["x"] ** 2 + errors["y"] ** 2 + errors["z"] ** 2)
    review.armed_t = float(t[0])
    t_zero = review.armed_t if scenario.time_base == "armed" else 0.0
    review.descent_end_t = descent_end(log.topic("control/setpoint"))
    steady = t <= review.descent_end_t
    event = disturbing_event(scenario.events)
    if event is not None:
        review.event = f"{type(event).__name__} at {event.t:g} s"
        review.event_t = t_zero + event.t
        for axis in AXES:
            e = errors[axis][steady]
            review.recovery[axis] = settling_time(t[steady], e, BAND[axis], review.event_t)
        review.recovery_3d = settling_time(
            t[steady], position[steady], TARGET_BAND_M, review.event_t
        )
        if isinstance(event, Displacement) and event.dz:
            setpoint = log.topic("control/setpoint")
            i = int(np.searchsorted(setpoint.t, review.event_t))
            ref_rate = float(setpoint.col("vz")[min(i, len(setpoint) - 1)])
            plant = plant_at(scenario, event.t, load_vehicle("auv"))
            review.recovery_bound_s = heave_recovery_bound(plant, event.dz, ref_rate, TARGET_BAND_M)
    noise = [e for e in scenario.events if isinstance(e, PositionNoise)]
    if noise:
        review.noise_t = t_zero + noise[-1].t
        segment = (t >= review.noise_t) & steady
        if segment.any():
            review.noise_rms_x = float(np.sqrt(np.nanmean(errors["x"][segment] ** 2)))
            review.noise_rms_3d = float(np.sqrt(np.nanmean(position[segment] ** 2)))
    return review


def review_flight(flight: Flight, scenario: Scenario, controller: str) -> Review:
    """The review of a flown run, marked incomplete if the mission or a process failed."""
    review = review_log(flight.log, scenario, controller, flight.published)
    review.completed = flight.completed
    review.wall_s = flight.wall_s
    review.problems += flight.problems
    return review


def run_case(name: str, controller: str, out: Path, margin: float = MARGIN_S) -> Review:
    """Fly one scenario with one controller and review its log."""
    scenario = load_scenario(name)
    folder = out / f"{scenario.name}-{controller}"
    folder.mkdir(parents=True, exist_ok=True)
    depth = spiral_depth(scenario, margin)
    flight = fly_spiral(
        folder,
        controller,
        depth,
        ("--scenario", name),
        whole_run=True,
        output=folder / "groundstation.log",
        timeout=WALL_TIMEOUT_S + depth / DESCENT_RATE,
    )
    return review_flight(flight, scenario, controller)


# --- the table ---------------------------------------------------------------------------


def _f(x: float, scale: float = 1.0, digits: int = 1) -> str:
    return f"{x * scale:.{digits}f}" if math.isfinite(x) else "-"


def _recovery(x: float) -> str:
    return f"{x:.1f}" if math.isfinite(x) else "never"


def _axes(values: dict[str, float], axes: tuple[str, ...], scale: float, digits: int = 1) -> str:
    return " / ".join(_f(values.get(a, math.nan), scale, digits) for a in axes)


HEADER = (
    "scenario",
    "ctrl",
    "completed",
    "sim s",
    "RMS x / y / z mm",
    "max x / y / z mm",
    "psi RMS / max mrad",
    "event",
    "recovery x / y / z / psi s",
    "saturated s",
    "messages",
    "lost",
)


def table_row(r: Review) -> list[str]:
    xyz = ("x", "y", "z")
    lost = "none" if not r.lost else ", ".join(f"{t} {p - n}" for t, p, n in r.lost)
    return [
        r.scenario,
        r.controller,
        "yes" if r.completed else "**no**",
        _f(r.duration_s, digits=0),
        _axes(r.rms, xyz, 1e3),
        _axes(r.max, xyz, 1e3),
        _axes(r.rms, ("psi",), 1e3) + " / " + _axes(r.max, ("psi",), 1e3),
        r.event or "-",
        " / ".join(_recovery(r.recovery.get(a, math.nan)) for a in AXES) if r.event else "-",
        _f(r.saturated_s),
        str(r.messages),
        lost,
    ]


def markdown_table(reviews: list[Review]) -> str:
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(table_row(r)) + " |" for r in reviews]
    return "\n".join(lines)


def paper_targets(r: Review) -> list[str]:
    """The issue's two targets for paper-robustness, met or not, with the figures."""
    met = r.recovery_3d <= TARGET_RECOVERY_S
    lines = [
        f"- **{r.controller}**: back within {TARGET_BAND_M * 100:.0f} cm of the path "
        f"{_recovery(r.recovery_3d)} s after the heave displacement (target "
        f"{TARGET_RECOVERY_S:.0f} s): **{'met' if met else 'not met'}**. The vertical thrust "
        f"allows no less than {_f(r.recovery_bound_s, digits=1)} s (bang-bang with the "
        "thrusters' full force, on the +20 % plant)."
    ]
    noise_met = max(r.noise_rms_x, r.noise_rms_3d) < TARGET_NOISE_RMS_M
    lines.append(
        f"- **{r.controller}**: RMS during the noise segment ({_f(r.noise_t - r.armed_t)} to "
        f"{_f(r.descent_end_t - r.armed_t)} s after arming, the end of the steady descent) "
        f"{_f(r.noise_rms_x, 1e3, 2)} mm in x, "
        f"{_f(r.noise_rms_3d, 1e3, 2)} mm in 3-D position (target below "
        f"{TARGET_NOISE_RMS_M * 1e3:.0f} mm): **{'met' if noise_met else 'not met'}**."
    )
    return lines


def report(reviews: list[Review], margin: float) -> str:
    """The markdown document: how it was made, the table, the paper-robustness targets."""
    lines = [
        "# Bundled scenarios through the real processes",
        "",
        f"`python -m tools.scenario_table` (`tools/scenario_table.py`): lockstep `sitl` and "
        f"`autopilot`, the paper's spiral at {DESCENT_RATE:g} m/s down, {margin:g} s of it after "
        "each scenario's last event, recorded on the bus by `groundstation record`.",
        "",
        DEFINITIONS,
        "",
        markdown_table(reviews),
    ]
    paper = [r for r in reviews if r.scenario == PAPER]
    if paper:
        lines += ["", "## paper-robustness: the issue's targets", ""]
        for r in paper:
            lines += paper_targets(r)
    problems = [(r, p) for r in reviews for p in r.problems]
    if problems:
        lines += ["", "## Problems", ""]
        lines += [f"- {r.scenario} / {r.controller}: {p}" for r, p in problems]
    return "\n".join(lines) + "\n"


def _names(text: str) -> list[str]:
    return [n for n in text.split(",") if n]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--scenarios",
        type=_names,
        default=None,
        metavar="A,B",
        help=f"bundled names or files (default: {', '.join(table_scenarios())})",
    )
    ap.add_argument(
        "--controllers",
        type=_names,
        default=list(CONTROLLERS),
        metavar="A,B",
        help="ladrc, pid or both (default both)",
    )
    ap.add_argument("--out", type=Path, default=OUT, help=f"run folders (default {OUT})")
    ap.add_argument(
        "--margin",
        type=float,
        default=MARGIN_S,
        metavar="S",
        help=f"seconds of flight after the last event (default {MARGIN_S:g})",
    )
    ap.add_argument(
        "--markdown",
        type=lambda text: Path(text) if text else None,
        default=DOCS,
        metavar="FILE",
        help=f"also write the report here (default {DOCS}; '' for nowhere else)",
    )
    args = ap.parse_args(argv)
    scenarios = args.scenarios or table_scenarios()
    for name in scenarios:
        try:
            load_scenario(name)  # a wrong name or a bad file stops here, before any run
        except ScenarioError as exc:
            ap.error(str(exc))
    for c in args.controllers:
        if c not in CONTROLLERS:
            ap.error(f"unknown controller {c!r} (ladrc, pid)")
    runs = [(name, c) for name in scenarios for c in args.controllers]
    reviews = []
    for k, (name, controller) in enumerate(runs, start=1):
        tag = f"[{k}/{len(runs)}] {name} / {controller}"
        depth = spiral_depth(load_scenario(name), args.margin)
        print(f"{tag}: flying the spiral to {depth:g} m ...", flush=True)
        r = run_case(name, controller, args.out, args.margin)
        reviews.append(r)
        lost = "nothing lost" if not r.lost else f"LOST {r.lost}"
        print(
            f"{tag}: {'completed' if r.completed else 'DID NOT COMPLETE'} in {r.wall_s:.0f} s, "
            f"{_f(r.duration_s, digits=0)} s simulated, {r.messages} messages, {lost}",
            flush=True,
        )
    text = report(reviews, args.margin)
    print()
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.md").write_text(text)
    if args.markdown:
        args.markdown.write_text(text)
    failed = [r for r in reviews if not r.completed or r.lost]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
