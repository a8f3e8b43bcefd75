"""One run of a campaign: a self-contained case in, a small result out.

A ``Case`` carries all it needs (the draw's scenario as TOML text, the vehicle file's text, the
gains, the seed), so a worker needs nothing but this package installed: no spec, no files.
``fly_case`` flies it in process with the autopilot's own controller and guidance
(sitl/closed_loop.py) and returns the figures of ``campaign.metrics``. A controller that
refuses its gains, or a draw whose values make no valid event, is a result (``refused``,
``invalid``), not an exception: a sweep is expected to find such corners.
"""

from __future__ import annotations

import functools
import os
import platform
import socket
import time
import tomllib
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import scipy
import tomli_w

from autopilot.core.controller import make_controller
from autopilot.core.defaults import CONTROL_RATE_HZ, nominal_gains
from autopilot.core.guidance import Guidance
from autopilot.core.ladrc import AxisGains
from autopilot.core.mission import MissionLimits, interpret
from autopilot.core.trajectory import PaperSpiral
from auvlink.geo import GeoOrigin
from auvlink.mavlink.spiral import paper_spiral_mission
from auvlink.vehicle import VehicleParams, parse_vehicle
from campaign.metrics import run_digest, run_metrics
from campaign.sampling import Draw
from campaign.sensors import vehicle_with
from campaign.spec import CampaignSpec
from campaign.survey import START_POSE, lawnmower
from kernels import compiled
from sitl.closed_loop import run_closed_loop
from sitl.dynamics import VehicleState
from sitl.scenario import ScenarioError, parse_scenario

STATUSES = ("ok", "refused", "invalid", "diverged", "failed")
"""``ok`` flown; ``refused`` the controller refused the gains; ``invalid`` the draw made no
valid event; ``diverged`` the state left the finite numbers; ``failed`` the task raised (or its
workers died) after every retry: flown again when the campaign is resumed."""
FINISHED = ("ok", "refused", "invalid", "diverged")
"""Statuses that a resumed campaign keeps: the run would end the same way again."""


@dataclass(frozen=True)
class Case:
    """Everything one run needs, and its place in the campaign."""

    run: str
    draw: int
    point: int
    controller: str
    seed: int
    duration: float
    mission: str
    scenario: str
    """The draw's scenario file (TOML), as ``sitl --scenario`` reads it."""
    vehicle: str
    """The vehicle file's text (with the draw's sensor fields)."""
    gains: tuple[tuple[str, str, float], ...] = ()
    nav: str = "ideal"
    """The navigation flown on: "ideal" or "sensors" (sitl/closed_loop.py)."""


def run_id(draw: int, point: int, controller: str) -> str:
    return f"d{draw:05d}-g{point:03d}-{controller}"


def scenario_name(spec_name: str, draw: int) -> str:
    return f"{spec_name}-d{draw:05d}"


def vehicle_text(spec: CampaignSpec) -> str:
    bundled = resources.files("auvlink") / "vehicles" / f"{spec.vehicle_name}.toml"
    if bundled.is_file():
        return bundled.read_text()
    return spec.vehicle.text or Path(spec.vehicle_name).read_text()


def scenario_toml(spec: CampaignSpec, draw: Draw) -> str:
    """The draw's scenario file: the base scenario's events, the displacement at arming, the
    drawn events; a header says how to fly it again."""
    events: list[dict] = []
    if spec.base is not None:
        base = tomllib.loads(spec.base.text)
        events += [dict(e) for e in base.get("event", [])]
    offsets = {k: v for k, v in draw.initial.items() if v}
    if offsets:
        events.append({"at": 0.0, "type": "displacement", **offsets})
    events += [dict(e) for e in draw.events]
    events.sort(key=lambda e: float(e.get("at", 0.0)))
    doc = {
        "name": scenario_name(spec.name, draw.index),
        "description": f"draw {draw.index} of campaign {spec.name}",
        "time_base": "armed",
        "event": events,
    }
    inputs = ", ".join(
        f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in draw.inputs.items()
    )
    nav = " --nav sensors --vehicle THE_DRAWS_VEHICLE" if spec.nav == "sensors" else ""
    header = [
        f"# Draw {draw.index} of campaign {spec.name} (spec sha256 {spec.digest[:16]}).",
        f"# Fly it again: sitl --lockstep --scenario THIS_FILE --seed {draw.seed}{nav}",
    ]
    if inputs:
        header.append(f"# Inputs: {inputs}")
    return "\n".join(header) + "\n" + tomli_w.dumps(doc)


def build_cases(spec: CampaignSpec, all_draws: list[Draw]) -> list[Case]:
    """Every run of the campaign, draw by draw (a draw's controllers and gain points side by
    side, so that an interrupted campaign has whole pairs)."""
    base_vehicle = vehicle_text(spec)
    cases = []
    for draw in all_draws:
        scenario = scenario_toml(spec, draw)
        vehicle = vehicle_with(base_vehicle, draw.sensors)
        for point in spec.gain_points:
            for controller in spec.controllers:
                cases.append(
                    Case(
                        run=run_id(draw.index, point.index, controller),
                        draw=draw.index,
                        point=point.index,
                        controller=controller,
                        seed=draw.seed,
                        duration=spec.duration,
                        mission=spec.mission,
                        scenario=scenario,
                        vehicle=vehicle,
                        gains=point.values,
                        nav=spec.nav,
                    )
                )
    return cases


def gains_for(vehicle: VehicleParams, values: tuple[tuple[str, str, float], ...]) -> dict:
    """The nominal gains with a gain point's values in place (``all`` first, then per axis)."""
    gains = nominal_gains(vehicle)
    nominal = dict(gains)
    ordered = sorted(values, key=lambda v: v[0] != "all")
    for axis, key, value in ordered:
        for a in gains if axis == "all" else (axis,):
            g = gains[a]
            if key == "b0_scale":
                gains[a] = AxisGains(g.wc, g.w0, nominal[a].b0 * value)
            else:
                gains[a] = AxisGains(**{**asdict(g), key: value})
    return gains


@functools.lru_cache(maxsize=8)
def _vehicle(text: str) -> VehicleParams:
    return parse_vehicle(text, "campaign vehicle")


def reference_for(case: Case, vehicle: VehicleParams):
    """The reference source and the starting state of a case's mission."""
    if case.mission == "eq36":
        spiral = PaperSpiral()
        p = spiral.sample(0.0).pos
        return spiral, VehicleState(0.0, p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0, 0.0)
    limits = MissionLimits.for_vehicle(vehicle)
    if case.mission == "survey":
        return Guidance(lawnmower(), START_POSE, limits), None
    depth = min(spiral_depth(case.duration), limits.max_depth)
    mission = interpret(paper_spiral_mission(depth=depth), GeoOrigin(), limits)
    return Guidance(mission, (0.0, 0.0, 0.0, 0.0), limits), None


def spiral_depth(duration: float) -> float:
    """Depth (m) of the spiral mission for a run of ``duration`` s: at the paper's 1 m/s down,
    still descending when the run ends (the transit to the start takes part of the time)."""
    return max(1.0, round(duration))


def worker_name() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def core_form() -> str:
    """Which form of the compiled modules this process flies: "compiled", "pure", or
    "compiled K of N" when its build lacks some of them (``kernels.compiled.loaded``)."""
    forms = list(compiled.loaded().values())
    done = forms.count("compiled")
    if done == 0:
        return "pure"
    return "compiled" if done == len(forms) else f"compiled {done} of {len(forms)}"


def fly_case(case: Case) -> dict:
    """Fly one case in process; its result (a JSON-ready dict, see the module doc).

    ``cpu_s`` is the CPU time of the thread that flew it: the run's own, without what the
    worker's other threads (its heartbeats, its transfers) spent meanwhile.
    """
    wall, cpu = time.perf_counter(), time.thread_time()
    result: dict = {
        "run": case.run,
        "draw": case.draw,
        "point": case.point,
        "controller": case.controller,
        "seed": case.seed,
        "worker": worker_name(),
        "form": core_form(),
        "reference": reference_digest(),
    }
    vehicle = _vehicle(case.vehicle)
    try:
        scenario = parse_scenario(case.scenario, f"draw {case.draw}", vehicle)
    except ScenarioError as exc:
        return {**result, "status": "invalid", "reason": str(exc)}
    try:
        controller = make_controller(
            vehicle, case.controller, CONTROL_RATE_HZ, gains_for(vehicle, case.gains)
        )
    except ValueError as exc:
        return {**result, "status": "refused", "reason": str(exc)}
    source, initial = reference_for(case, vehicle)
    log = run_closed_loop(
        vehicle, controller, source, case.duration, initial, scenario, seed=case.seed,
        nav=case.nav,
    )  # fmt: skip
    names = tuple(t.name for t in vehicle.thrusters)
    finite = bool(np.isfinite(log.truth).all() and np.isfinite(log.thrust).all())
    result["status"] = "ok" if finite else "diverged"
    result["reason"] = "" if finite else "the state or the thrust left the finite numbers"
    result["digest"] = run_digest(log)
    if finite:
        result["metrics"] = run_metrics(log, scenario, names)
    result["wall_s"] = time.perf_counter() - wall
    result["cpu_s"] = time.thread_time() - cpu
    return result


REFERENCE_SCENARIO = """\
name = "campaign-reference"
time_base = "armed"

[[event]]
at = 0.0
type = "parameters"
scale = { m11 = 1.2, d33 = 0.9 }

[[event]]
at = 1.0
type = "current"
speed = 0.2
towards_deg = 30.0

[[event]]
at = 2.0
type = "nav-noise"
x = 0.02
y = 0.01
"""


def reference_case() -> Case:
    """A short run every worker flies before it is trusted: spiral, current, noise, drag."""
    text = (resources.files("auvlink") / "vehicles" / "auv.toml").read_text()
    return Case("reference", 0, 0, "ladrc", 12345, 5.0, "spiral", REFERENCE_SCENARIO, text)


@functools.cache
def reference_digest() -> str:
    """The digest of ``reference_case`` in this process (flown once, on first use)."""
    case = reference_case()
    vehicle = _vehicle(case.vehicle)
    scenario = parse_scenario(case.scenario, "reference", vehicle)
    controller = make_controller(vehicle, case.controller, CONTROL_RATE_HZ)
    source, initial = reference_for(case, vehicle)
    log = run_closed_loop(
        vehicle, controller, source, case.duration, initial, scenario, seed=case.seed
    )
    return run_digest(log)


def environment() -> dict[str, str]:
    """What a worker's numbers depend on, for a message when its digest differs."""
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "machine": platform.machine(),
        "host": socket.gethostname(),
    }


def worker_check() -> dict[str, str]:
    """What a worker says before the campaign: its reference digest, the form of the core it
    flies and its environment."""
    return {"digest": reference_digest(), "form": core_form(), **environment()}
