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
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from autopilot.core.controller import ControlOutput, MotionController
from autopilot.core.thruster_monitor import ThrusterFailure
from autopilot.core.trajectory import ReferenceSource, Trajectory, reference_of
from auvlink.records import NavFix
from auvlink.vehicle import VehicleParams
from sitl.dynamics import VehicleModel, VehicleState
from sitl.events import Event, EventPlayer, LinkFault
from sitl.link_impairment import LinkImpairment
from sitl.scenario import Scenario
from sitl.sensors import NavSensor


@dataclass
class RunLog:
    """Columns sampled at every control tick (arrays of shape (n,) or (n, 4))."""

    t: np.ndarray
    truth: np.ndarray
    truth_velocity: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    estimate: np.ndarray
    estimate_velocity: np.ndarray
    disturbance: np.ndarray
    force: np.ndarray
    thrust: np.ndarray
    saturated: np.ndarray
    meta: dict = field(default_factory=dict)
    thruster_failures: list[ThrusterFailure] = field(default_factory=list)
    """What the controller's thruster monitor convicted during the run, in order."""

    def tracking_error(self) -> np.ndarray:
        """Reference minus truth per axis, yaw wrapped."""
        e = self.reference - self.truth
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
) -> RunLog:
    """Fly ``trajectory`` for ``duration`` s; events fire at their times (from t = 0)."""
    reference = reference_of(trajectory)
    model = VehicleModel(vehicle, initial)
    sensor = NavSensor(seed)
    if isinstance(events, Scenario):
        event_list, time_base = events.events, events.time_base
    else:
        event_list, time_base = tuple(events), "simulation"
    player = EventPlayer(event_list, model, sensor, random.Random(f"events-{seed}"), time_base)
    links = any(isinstance(e, LinkFault) for e in event_list)
    fix_link = player.link_to_autopilot if links else None
    thrust_link = player.link_from_autopilot
    control_rate = 1.0 / controller.h
    k_ctrl = _rate_divisor(vehicle.physics_rate, control_rate, "control")
    k_sens = _rate_divisor(vehicle.physics_rate, sensor_rate or control_rate, "sensor")
    n_ticks = int(round(duration * control_rate))
    rows: list[tuple] = []
    fix = sensor.measure(model.state)
    controller.reset(fix)
    step = 0
    h_ctrl = controller.h
    for tick in range(n_ticks):
        t = model.t
        player.update(t)
        state = model.state
        measured = player.measure(state) if step % k_sens == 0 else None
        fix = _deliver(fix_link, measured, t, fix)
        ref = reference(t, fix)
        out = controller.update(fix, ref)
        if links:
            thrust_link.push(out.thrust, t)
            for thrust in thrust_link.pop_due(t):
                model.command_thrust(thrust)
        else:
            model.command_thrust(out.thrust)
        rows.append(_row(state, ref, out))
        if k_sens >= k_ctrl:  # no fix between control ticks: the steps in one go
            model.run_steps(k_ctrl)
            step += k_ctrl
        else:
            for _ in range(k_ctrl):
                model.step()
                step += 1
                if step % k_sens == 0:
                    fix = _deliver(fix_link, player.measure(model.state), model.t, fix)
        if progress is not None and tick % 1000 == 0:
            progress(tick * h_ctrl)
    log = _to_log(rows, meta={"vehicle": vehicle.name, "duration": duration})
    log.thruster_failures = list(controller.failures)
    return log


def _deliver(
    link: LinkImpairment | None, measured: NavFix | None, t: float, last: NavFix
) -> NavFix:
    """The fix the controller has at t: the newest to arrive, else the one it had."""
    if link is not None:
        if measured is not None:
            link.push(measured, t)
        arrived = link.pop_due(t)
        measured = arrived[-1] if arrived else None
    return last if measured is None else measured


def _row(s: VehicleState, ref, out: ControlOutput) -> tuple:
    return (
        s.t,
        s.x,
        s.y,
        s.z,
        s.psi,
        s.u,
        s.v,
        s.w,
        s.r,
        *ref.pos,
        *ref.vel,
        *out.position,
        *out.velocity,
        *out.disturbance,
        *out.force_body,
        out.saturated,
        *out.thrust,
    )


def _to_log(rows: list[tuple], meta: dict) -> RunLog:
    a = np.array(rows, dtype=float)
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
        estimate=a[:, 17:21],
        estimate_velocity=a[:, 21:25],
        disturbance=a[:, 25:29],
        force=a[:, 29:33],
        saturated=a[:, 33].astype(bool),
        thrust=a[:, 34:],
        meta=meta,
    )
