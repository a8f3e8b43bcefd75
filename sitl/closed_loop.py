"""Plant, sensor and controller in one process, each at its own rate: for tests and tools.

The physics runs at the vehicle's physics rate; the sensor and the controller run every
``physics_rate / rate`` physics steps. At control tick k the sensor has just sampled the state
at t_k, the controller tracks the reference of t_k, and its thrust is held until t_k+1. Every
record is taken at that same instant, so no error is computed against a reference a sample
away (that mistake looks like a constant lag of one period times the speed).

The controller is the one the autopilot process runs (make_controller): its thruster monitor
drops a thruster it finds failed from the allocation here as there, and the run's log lists
what it convicted (``thruster_failures``).

Events (a list, timed from t = 0, or a Scenario on its own time base, "armed" being the start of
the run) go through the same EventPlayer as in the ``sitl`` process: during a dropout the
controller keeps the last fix, and a link event impairs the fixes on their way to the controller
and the thrust commands on their way back.

Navigation: ``nav="ideal"`` (the paper's) gives the controller the true pose, with the noise and
bias events ask for; ``nav="sensors"`` samples the simulator's sensor models and flies on the
autopilot's estimator's fix (sitl/nav_in_loop.py), the scenario's sensor faults acting on the
sensors. The estimator starts at its first position fix; the log starts there too (before it
the vehicle has no fix and flies nothing, as the autopilot). The log's ``fix`` is the pose the
controller was given, so the tracking error splits into ``control_error`` (reference minus
fix) and ``navigation_error`` (fix minus truth).
"""

from __future__ import annotations

import random
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np

from autopilot.core.controller import ControlOutput, MotionController
from autopilot.core.navigation.estimator import NavEstimate
from autopilot.core.navigation.source import NavSource
from autopilot.core.thruster_monitor import ThrusterFailure
from autopilot.core.trajectory import ReferenceSample, ReferenceSource, Trajectory, reference_of
from auvlink.records import NavFix
from auvlink.topics import NavInnovation
from auvlink.vehicle import VehicleParams
from sitl.dynamics import VehicleModel, VehicleState
from sitl.events import Event, EventPlayer, LinkFault, NavBias, PositionNoise
from sitl.link_impairment import LinkImpairment
from sitl.nav_in_loop import SensorNavigation
from sitl.scenario import Scenario
from sitl.sensors import NavSensor

NavMode = Literal["ideal", "sensors"]
IDEAL_FIX_EVENTS = (PositionNoise, NavBias)
"""Events that act on the ideal fix alone: with the sensors, their faults are the sensors'."""


@dataclass
class RunLog:
    """Columns sampled at every control tick (arrays of shape (n,) or (n, 4))."""

    t: np.ndarray
    truth: np.ndarray
    truth_velocity: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    fix: np.ndarray
    """The pose the controller was given: the measured one (ideal) or the estimator's."""
    estimate: np.ndarray
    """The controller's observers' position (LADRC's ESO; PID's filtered measurement)."""
    estimate_velocity: np.ndarray
    disturbance: np.ndarray
    force: np.ndarray
    thrust: np.ndarray
    saturated: np.ndarray
    meta: dict = field(default_factory=dict)
    thruster_failures: list[ThrusterFailure] = field(default_factory=list)
    """What the controller's thruster monitor convicted during the run, in order."""
    innovations: list[NavInnovation] = field(default_factory=list)
    """Each sensor reading as the estimator judged it (nav="sensors"), in order."""
    nav_estimates: list[NavEstimate] = field(default_factory=list)
    """The estimator's estimate with its variances at 10 Hz (nav="sensors")."""

    def tracking_error(self) -> np.ndarray:
        """Reference minus truth per axis, yaw wrapped."""
        return _wrapped(self.reference - self.truth)

    def control_error(self) -> np.ndarray:
        """Reference minus the fix flown on per axis, yaw wrapped: what the controller missed."""
        return _wrapped(self.reference - self.fix)

    def navigation_error(self) -> np.ndarray:
        """The fix flown on minus truth per axis, yaw wrapped: what navigation got wrong.
        With ``control_error`` it adds up to ``tracking_error`` (yaw modulo 2 pi)."""
        return _wrapped(self.fix - self.truth)


def _wrapped(e: np.ndarray) -> np.ndarray:
    e[:, 3] = (e[:, 3] + np.pi) % (2 * np.pi) - np.pi
    return e


def _rate_divisor(physics_rate: float, rate: float, what: str) -> int:
    k = physics_rate / rate
    if rate <= 0 or abs(k - round(k)) > 1e-9 or round(k) < 1:
        raise ValueError(f"{what} rate {rate:g} Hz must divide the physics rate {physics_rate:g}")
    return round(k)


def run_closed_loop(
    vehicle: VehicleParams,
    controller: MotionController,
    trajectory: Trajectory | ReferenceSource,
    duration: float,
    initial: VehicleState | None = None,
    events: Sequence[Event] | Scenario = (),
    sensor_rate: float | None = None,
    seed: int = 0,
    progress: Callable[[float], None] | None = None,
    nav: NavMode = "ideal",
    navigation: NavSource | None = None,
) -> RunLog:
    """Fly ``trajectory`` for ``duration`` s; events fire at their times (from t = 0).

    ``nav`` "ideal" or "sensors" (module docstring); ``navigation`` the estimator in the loop
    with its parameters (default: sitl.nav_in_loop.calibrated_source).
    """
    if nav not in get_args(NavMode):
        raise ValueError(f"nav must be one of {', '.join(get_args(NavMode))}, got {nav!r}")
    reference = reference_of(trajectory)
    model = VehicleModel(vehicle, initial)
    sensor = NavSensor(seed)
    seafloor = None
    if isinstance(events, Scenario):
        event_list, time_base, seafloor = events.events, events.time_base, events.seafloor_depth
    else:
        event_list, time_base = tuple(events), "simulation"
    if nav == "sensors":
        for e in event_list:
            if isinstance(e, IDEAL_FIX_EVENTS):
                raise ValueError(
                    f"{type(e).__name__} at {e.t:g} s acts on the ideal fix only; with "
                    "nav='sensors' the sensors' own noise and faults apply"
                )
    player = EventPlayer(event_list, model, sensor, random.Random(f"events-{seed}"), time_base)
    links = any(isinstance(e, LinkFault) for e in event_list)
    fix_link = player.link_to_autopilot if links else None
    thrust_link = player.link_from_autopilot
    control_rate = 1.0 / controller.h
    k_ctrl = _rate_divisor(vehicle.physics_rate, control_rate, "control")
    k_sens = _rate_divisor(vehicle.physics_rate, sensor_rate or control_rate, "sensor")
    n_ticks = int(round(duration * control_rate))
    rows = array("d")
    sensing: SensorNavigation | None = None
    fix: NavFix | None = None
    if nav == "sensors":
        sensing = SensorNavigation(
            vehicle, k_sens / vehicle.physics_rate, seed, player.nav_faults, seafloor,
            navigation, fix_link,
        )  # fmt: skip
    else:
        fix = sensor.measure(model.state)
        controller.reset(fix)
    step = 0
    h_ctrl = controller.h
    for tick in range(n_ticks):
        t = model.t
        player.update(t)
        state = model.state
        if sensing is None:
            measured = player.measure(state) if step % k_sens == 0 else None
            fix = _deliver(fix_link, measured, t, fix)
        elif step % k_sens == 0:
            fix = _estimated(sensing, state, model, fix, controller)
        if fix is None:  # the estimator has not started: no fix, nothing flown
            model.run_steps(k_ctrl)
            step += k_ctrl
            continue
        ref = reference(t, fix)
        out = controller.update(fix, ref)
        if links:
            thrust_link.push(out.thrust, t)
            for thrust in thrust_link.pop_due(t):
                model.command_thrust(thrust)
        else:
            model.command_thrust(out.thrust)
        _record(rows, state, ref, fix, out)
        if k_sens >= k_ctrl:  # no fix between control ticks: the steps in one go
            model.run_steps(k_ctrl)
            step += k_ctrl
        else:
            for _ in range(k_ctrl):
                model.step()
                step += 1
                if step % k_sens != 0:
                    continue
                if sensing is None:
                    fix = _deliver(fix_link, player.measure(model.state), model.t, fix)
                else:
                    fix = _estimated(sensing, model.state, model, fix, controller)
        if progress is not None and tick % 1000 == 0:
            progress(tick * h_ctrl)
    meta = {"vehicle": vehicle.name, "duration": duration, "nav": nav}
    if not rows:
        raise ValueError(f"the estimator had no position fix in {duration:g} s: nothing flown")
    log = _to_log(rows, RECORDED + len(controller.allocator.thrusters), meta)
    log.thruster_failures = list(controller.failures)
    if sensing is not None:
        log.innovations = sensing.innovations
        log.nav_estimates = sensing.estimates
        meta["nav_counts"] = sensing.source.counts_line()
        meta["stale_frames"] = sensing.stale_frames
    return log


def _estimated(
    sensing: SensorNavigation, state: VehicleState, model: VehicleModel, last: NavFix | None,
    controller: MotionController,
) -> NavFix | None:  # fmt: skip
    """The estimator's fix after the sample at ``state``, else the last one; the observers
    start at the first."""
    fix = sensing.measure(state, model)
    if fix is None:
        return last
    if last is None:
        controller.reset(fix)
    return fix


def _deliver(
    link: LinkImpairment | None, measured: NavFix | None, t: float, last: NavFix | None
) -> NavFix | None:
    """The fix the controller has at t: the newest to arrive, else the one it had."""
    if link is not None:
        if measured is not None:
            link.push(measured, t)
        arrived = link.pop_due(t)
        measured = arrived[-1] if arrived else None
    return last if measured is None else measured


RECORDED = 38
"""Columns of a tick before the thrusts: time, state (8), reference pose and velocity (8), fix
(4), the observers' position, velocity and disturbance (12), body force (4), saturated."""


def _record(
    rows: array[float], s: VehicleState, ref: ReferenceSample, fix: NavFix, out: ControlOutput
) -> None:
    """Append one tick's columns to ``rows``: doubles in one flat array, where a tuple a tick
    kept 46 Python floats alive (150 MB for a 1000 s run) for numpy to unpack at the end."""
    p, v = ref.pos, ref.vel
    e, d, z, f = out.position, out.velocity, out.disturbance, out.force_body
    rows.extend((
        s.t, s.x, s.y, s.z, s.psi, s.u, s.v, s.w, s.r,
        p[0], p[1], p[2], p[3], v[0], v[1], v[2], v[3],
        fix.x, fix.y, fix.z, fix.psi,
        e[0], e[1], e[2], e[3], d[0], d[1], d[2], d[3], z[0], z[1], z[2], z[3],
        f[0], f[1], f[2], f[3],
        1.0 if out.saturated else 0.0,
    ))  # fmt: skip
    rows.extend(out.thrust)


def _to_log(rows: array[float], width: int, meta: dict) -> RunLog:
    a = np.frombuffer(rows, dtype=float).reshape(-1, width)
    t = a[:, 0]
    truth = a[:, 1:5]
    u, v, w, r = a[:, 5], a[:, 6], a[:, 7], a[:, 8]
    c, s = np.cos(truth[:, 3]), np.sin(truth[:, 3])
    truth_vel = np.column_stack([u * c - v * s, u * s + v * c, w, r])
    return RunLog(
        t=t,
        truth=truth,
        truth_velocity=truth_vel,
        reference=a[:, 9:13],
        reference_velocity=a[:, 13:17],
        fix=a[:, 17:21],
        estimate=a[:, 21:25],
        estimate_velocity=a[:, 25:29],
        disturbance=a[:, 29:33],
        force=a[:, 33:37],
        saturated=a[:, 37].astype(bool),
        thrust=a[:, 38:],
        meta=meta,
    )
