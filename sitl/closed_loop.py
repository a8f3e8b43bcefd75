"""Plant, sensor and controller in one process, each at its own rate: for tests and tools.

The physics runs at the vehicle's physics rate; the sensor and the controller run every
``physics_rate / rate`` physics steps. At control tick k the sensor has just sampled the state
at t_k, the controller tracks the reference of t_k, and its thrust is held until t_k+1. Every
record is taken at that same instant, so no error is computed against a reference a sample
away (REFERENCES.md: the constant-lag mistake).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from autopilot.controller import ControlOutput, MotionController
from autopilot.trajectory import ReferenceSource, Trajectory, reference_of
from auvlink.vehicle import VehicleParams
from sitl.dynamics import VehicleModel, VehicleState
from sitl.events import Event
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
    events: Sequence[Event] = (),
    sensor_rate: float | None = None,
    seed: int = 0,
    progress: Callable[[float], None] | None = None,
) -> RunLog:
    """Fly ``trajectory`` for ``duration`` s; events fire at their times (from t = 0)."""
    reference = reference_of(trajectory)
    model = VehicleModel(vehicle, initial)
    sensor = NavSensor(seed)
    control_rate = 1.0 / controller.h
    k_ctrl = _rate_divisor(vehicle.physics_rate, control_rate, "control")
    k_sens = _rate_divisor(vehicle.physics_rate, sensor_rate or control_rate, "sensor")
    pending = sorted(events, key=lambda e: e.t)
    n_ticks = int(round(duration * control_rate))
    rows: list[tuple] = []
    fix = sensor.measure(model.state)
    controller.reset(fix)
    step = 0
    h_ctrl = controller.h
    for tick in range(n_ticks):
        t = model.t
        while pending and pending[0].t <= t + 1e-9:
            pending.pop(0).apply(model, sensor)
        state = model.state
        if step % k_sens == 0:
            fix = sensor.measure(state)
        ref = reference(t, fix)
        out = controller.update(fix, ref)
        model.command_thrust(out.thrust)
        rows.append(_row(state, ref, out))
        for _ in range(k_ctrl):
            model.step()
            step += 1
            if step % k_sens == 0 and k_sens < k_ctrl:
                fix = sensor.measure(model.state)
        if progress is not None and tick % 1000 == 0:
            progress(tick * h_ctrl)
    return _to_log(rows, meta={"vehicle": vehicle.name, "duration": duration})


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
