"""Many draws of the in-process LADRC flight at once: one NumPy lane per draw.

It flies what ``sitl.closed_loop.run_closed_loop`` flies with ``make_controller(vehicle,
"ladrc")`` on a reference that is a function of time (the paper's spiral, eq. 36), under the
events of the paper's robustness case drawn per lane: a parameter scale, a constant current, a
displacement, position noise. Anything else (a mission flown by guidance, a thruster fault,
a link fault, a dropout) raises ``UnbatchableError``: such a draw is flown by the scalar loop.

Every operation is the scalar definition's (sitl/dynamics.py, autopilot/core/observer.py,
ladrc.py, controller.py, allocation.py), in the same order of evaluation: IEEE addition,
multiplication, division, fmod and abs are correctly rounded in NumPy as in Python, and on this
machine NumPy's float64 sin and cos return libm's values, so a lane flies the scalar run's
floats bit for bit (tests/unit/kernels/test_ensemble.py checks it). The constants (observer
gains, PD gains, the allocation's pseudo-inverse and columns, the thruster lag) are read from
the scalar objects, not derived again. The thruster monitor is not flown: it only observes
until it convicts, and a conviction is what ``UnbatchableError`` flights are for.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.core.controller import MotionController, make_controller
from autopilot.core.ladrc import AxisGains, LadrcAxis
from autopilot.core.trajectory import Trajectory
from auvlink.geo import wrap_angle
from auvlink.vehicle import VehicleParams
from sitl.closed_loop import RunLog
from sitl.dynamics import VehicleModel, VehicleState, _RigidBody
from sitl.events import (
    TIME_TOLERANCE,
    Displacement,
    Event,
    OceanCurrent,
    ParameterScale,
    PositionNoise,
    TimeBase,
)

BATCHABLE = (ParameterScale, OceanCurrent, Displacement, PositionNoise)
"""The events a lane can carry."""

TWO_PI = 2.0 * math.pi


class UnbatchableError(ValueError):
    """A draw the kernel cannot fly; the message says why. Fly it with the scalar loop."""


@dataclass(frozen=True)
class Lane:
    """One draw: its events (timed as a Scenario's) and the seed of its sensor noise."""

    events: tuple[Event, ...]
    seed: int
    time_base: TimeBase = "simulation"


@dataclass
class EnsembleLog:
    """Columns at every control tick: ``t`` (n,), ``reference`` (n, 4), and per lane
    ``columns`` (n, 37, lanes) in the order of ``sitl.closed_loop``'s rows after the
    reference: truth pose, body velocity, the fix flown on, estimate, estimated velocity,
    disturbance, body force, saturated, thrust."""

    t: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    columns: np.ndarray
    meta: dict

    def run_log(self, lane: int) -> RunLog:
        """Lane ``lane`` as the RunLog the scalar loop returns (no thruster failures)."""
        c = self.columns[:, :, lane]
        truth = c[:, 0:4]
        u, v, w, r = c[:, 4], c[:, 5], c[:, 6], c[:, 7]
        cos, sin = np.cos(truth[:, 3]), np.sin(truth[:, 3])
        truth_vel = np.column_stack([u * cos - v * sin, u * sin + v * cos, w, r])
        return RunLog(
            t=self.t,
            truth=truth.copy(),
            truth_velocity=truth_vel,
            reference=self.reference,
            reference_velocity=self.reference_velocity,
            fix=c[:, 8:12].copy(),
            estimate=c[:, 12:16].copy(),
            estimate_velocity=c[:, 16:20].copy(),
            disturbance=c[:, 20:24].copy(),
            force=c[:, 24:28].copy(),
            saturated=c[:, 28].astype(bool),
            thrust=c[:, 29:].copy(),
            meta=dict(self.meta),
        )


def wrap(a: np.ndarray) -> np.ndarray:
    """``auvlink.geo.wrap_angle`` lane by lane, the same operations in the same order."""
    a = np.fmod(a + math.pi, TWO_PI)
    a = np.where(a <= 0.0, a + TWO_PI, a)
    return a - math.pi


class _Plant:
    """The lanes' plant constants, read from the scalar model's own (sitl/dynamics.py)."""

    def __init__(self, params: list[VehicleParams]) -> None:
        self.params = params
        n = len(params)
        self.k = {name: np.empty(n) for name in _PLANT_CONSTANTS}
        for i, p in enumerate(params):
            self.set(i, p)

    def set(self, i: int, p: VehicleParams) -> None:
        self.params[i] = p
        body = _RigidBody(p)
        for name in _PLANT_CONSTANTS[:-1]:
            self.k[name][i] = getattr(body, name)
        self.k["ez"][i] = 0.0 - p.net_buoyancy


_PLANT_CONSTANTS = (
    *("m11", "m22", "l11", "q11", "l22", "q22", "l33", "q33", "l44", "q44", "m21"),
    *("i11", "i22", "i33", "i44", "ez"),
)


def _derivative(k: dict, cur: np.ndarray, p, u, v, w, r, X, Y, Z, N, out: np.ndarray) -> None:
    """sitl/dynamics.py's derivative (with a current; zero is exact) into ``out`` (8, lanes)."""
    c, s = np.cos(p), np.sin(p)
    cx, cy, cz = cur
    uc = c * cx + s * cy
    vc = c * cy - s * cx
    ur, vr, wr = u - uc, v - vc, w - cz
    out[0] = u * c - v * s
    out[1] = u * s + v * c
    out[2] = w
    out[3] = r
    out[4] = (X + k["m22"] * vr * r - (k["l11"] + k["q11"] * np.abs(ur)) * ur) * k["i11"] + r * vc
    out[5] = (Y - k["m11"] * ur * r - (k["l22"] + k["q22"] * np.abs(vr)) * vr) * k["i22"] - r * uc
    out[6] = (Z - (k["l33"] + k["q33"] * np.abs(wr)) * wr) * k["i33"]
    out[7] = (N - k["m21"] * ur * vr - (k["l44"] + k["q44"] * np.abs(r)) * r) * k["i44"]


def _column(values: Sequence[float]) -> np.ndarray:
    return np.array(values, dtype=float).reshape(-1, 1)


class _Controller:
    """The four LADRC loops, the rotation and the allocation of ``MotionController``, per lane."""

    def __init__(self, scalar: MotionController, lanes: int) -> None:
        loops = scalar._loops
        if not all(isinstance(loop, LadrcAxis) for loop in loops):
            raise UnbatchableError("the ensemble flies LADRC loops only")
        eso = [loop.eso for loop in loops]
        self.h = scalar.h
        self.l1 = _column([e.l1 for e in eso])
        self.l2 = _column([e.l2 for e in eso])
        self.l3 = _column([e.l3 for e in eso])
        self.b0 = _column([e.b0 for e in eso])
        self.kp = _column([loop.kp for loop in loops])
        self.kd = _column([loop.kd for loop in loops])
        self.half_h2 = 0.5 * self.h * self.h
        alloc = scalar.allocator
        self.pinv = [_column(row) for row in zip(*alloc._pinv_rows, strict=True)]
        """Four columns (thrusters, 1): the pseudo-inverse's weights of X, Y, Z and N."""
        self.b_cols = [_column(col) for col in alloc._b_cols]
        self.limits = _column(alloc._limits)
        self.groups = [np.array(g, dtype=int) for g in alloc._groups if g]
        self.z = np.zeros((3, 4, lanes))
        self.p = np.zeros((3, 4, lanes))

    def reset(self, pose: np.ndarray) -> None:
        self.z[:] = 0.0
        self.p[:] = 0.0
        self.z[0] = self.p[0] = pose

    def update(self, pose: np.ndarray, pos, vel, acc) -> tuple:
        """One control step: (thrust (thrusters, lanes), body force (4, lanes), saturated)."""
        p1, p2, p3 = self.p
        e = pose - p1
        e[3] = wrap(e[3])
        z1 = p1 + self.l1 * e
        z2 = p2 + self.l2 * e
        z3 = p3 + self.l3 * e
        self.z = np.stack((z1, z2, z3))
        er = _column(pos) - z1
        er[3] = wrap(er[3])
        u0 = _column(acc) + self.kp * er + self.kd * (_column(vel) - z2)
        fx, fy, fz, fn = (u0 - z3) / self.b0
        c, s = np.cos(pose[3]), np.sin(pose[3])
        thrust, force, saturated = self._allocate((c * fx + s * fy, -s * fx + c * fy, fz, fn))
        X, Y, Z, N = force
        applied = np.stack((c * X - s * Y, s * X + c * Y, Z, N))
        bu = self.b0 * applied + z3
        self.p = np.stack((z1 + self.h * z2 + self.half_h2 * bu, z2 + self.h * bu, z3))
        return thrust, force, saturated

    def _allocate(self, body: tuple) -> tuple:
        fx, fy, fz, fn = body
        a, b, c, d = self.pinv
        thrust = a * fx + b * fy + c * fz + d * fn
        saturated = np.zeros(fx.shape, dtype=bool)
        for group in self.groups:
            mag = np.abs(thrust[group])
            lim = self.limits[group]
            over = mag > lim
            ratio = np.divide(lim, mag, out=np.ones_like(mag), where=over)
            scale = np.minimum(ratio.min(axis=0), 1.0)
            saturated |= scale < 1.0
            thrust[group] *= scale
        force = np.zeros((4, fx.shape[0]))
        for i, col in enumerate(self.b_cols):
            force += col * thrust[i]
        X, Y, Z, N = force
        off = np.abs(X - fx) + np.abs(Y - fy) + np.abs(Z - fz) + np.abs(N - fn)
        size = 1.0 + np.abs(fx) + np.abs(fy) + np.abs(fz) + np.abs(fn)
        saturated |= off > 1e-6 * size
        return thrust, force, saturated


def fly_ensemble(
    vehicle: VehicleParams,
    trajectory: Trajectory,
    duration: float,
    initial: VehicleState,
    lanes: Sequence[Lane],
    gains: dict[str, AxisGains] | None = None,
    rate_hz: float = 100.0,
    record: bool = True,
) -> EnsembleLog | None:
    """Fly every lane for ``duration`` s; their columns (``record``), else None.

    Raises ``UnbatchableError`` for a lane with an event the kernel does not fly."""
    for lane in lanes:
        for e in lane.events:
            if not isinstance(e, BATCHABLE):
                raise UnbatchableError(f"a {type(e).__name__} event is flown by the scalar loop")
            if isinstance(e, OceanCurrent) and e.duration is not None:
                raise UnbatchableError("a current that ends is flown by the scalar loop")
    n = len(lanes)
    scalar = make_controller(vehicle, "ladrc", rate_hz, gains, detect_failures=False)
    ctrl = _Controller(scalar, n)
    model = VehicleModel(vehicle, initial)
    h, lag, t0 = model.h, model._lag, initial.t
    k_ctrl = round(vehicle.physics_rate / rate_hz)
    if k_ctrl < 1 or abs(vehicle.physics_rate / rate_hz - k_ctrl) > 1e-9:
        raise UnbatchableError(f"control rate {rate_hz:g} Hz must divide the physics rate")
    n_ticks = int(round(duration * rate_hz))
    times = [t0 + tick * k_ctrl * h for tick in range(n_ticks)]
    schedule = _schedule(lanes, times)

    plant = _Plant([vehicle] * n)
    k = plant.k
    state = np.empty((8, n))
    state[:] = _column((initial.x, initial.y, initial.z, initial.psi, initial.u, initial.v,
                        initial.w, initial.r))  # fmt: skip
    current = np.zeros((3, n))
    noise = np.zeros((4, n))
    rngs = [random.Random(lane.seed) for lane in lanes]
    noisy: list[int] = []
    tau = np.zeros((4, n))
    tau_cmd = np.zeros((4, n))
    effective = [_column(col) for col in model._effective]
    cmd_limit = _column(model._limits)
    ctrl.reset(state[:4].copy())
    hh, h6 = 0.5 * h, h / 6.0
    stages = np.empty((4, 8, n))
    rows: list[np.ndarray] = []
    refs: list[tuple] = []
    for tick, t in enumerate(times):
        due = schedule.get(tick)
        if due:
            for i, event in due:
                _apply(event, i, state, current, noise, plant)
            noisy = np.flatnonzero(noise.any(axis=0)).tolist()
        pose = state[:4].copy()
        if noisy:
            _add_noise(pose, noise, noisy, rngs)
        ref = trajectory.sample(t)
        thrust, force, saturated = ctrl.update(pose, ref.pos, ref.vel, ref.acc)
        cmd = np.minimum(np.maximum(thrust, -cmd_limit), cmd_limit)
        tau_cmd = np.zeros((4, n))
        for i, col in enumerate(effective):
            tau_cmd += col * cmd[i]
        if record:
            z = ctrl.z
            rows.append(
                np.concatenate((state, pose, z[0], z[1], z[2], force, saturated[None], thrust))
            )
            refs.append((*ref.pos, *ref.vel))
        for _ in range(k_ctrl):
            tau += lag * (tau_cmd - tau)
            X, Y, Z, N = tau
            FZ = Z + k["ez"]
            _derivative(k, current, *state[3:], X, Y, FZ, N, stages[0])
            for j, step in ((1, hh), (2, hh), (3, h)):
                arg = state[3:] + step * stages[j - 1][3:]
                _derivative(k, current, *arg, X, Y, FZ, N, stages[j])
            k1, k2, k3, k4 = stages
            incr = k2 + k3
            incr *= 2.0
            incr = k1 + incr
            incr += k4
            state += h6 * incr
            p = state[3]
            out = (p > math.pi) | (p <= -math.pi)
            if out.any():
                state[3] = np.where(out, wrap(p), p)
    if not record:
        return None
    reference = np.array(refs)
    return EnsembleLog(
        t=np.array(times),
        reference=reference[:, :4],
        reference_velocity=reference[:, 4:],
        columns=np.array(rows),
        meta={"vehicle": vehicle.name, "duration": duration},
    )


def _schedule(lanes: Sequence[Lane], times: list[float]) -> dict[int, list[tuple[int, Event]]]:
    """tick -> the (lane, event) pairs due at it, each lane's in its player's order."""
    schedule: dict[int, list[tuple[int, Event]]] = {}
    t_first = times[0] if times else 0.0
    for i, lane in enumerate(lanes):
        base = t_first if lane.time_base == "armed" else 0.0
        due = np.array([t - base for t in times]) + TIME_TOLERANCE
        for e in sorted(lane.events, key=lambda e: e.t):
            tick = int(np.searchsorted(due, e.t, side="left"))
            if tick < len(times):
                schedule.setdefault(tick, []).append((i, e))
    return dict(sorted(schedule.items()))


def _apply(event: Event, i: int, state, current, noise, plant: _Plant) -> None:
    """One lane's event, as the EventPlayer applies it to a model and a sensor."""
    if isinstance(event, ParameterScale):
        plant.set(i, plant.params[i].scaled(**dict(event.factors)))
    elif isinstance(event, OceanCurrent):
        current[:, i] = (event.north + 0.0, event.east + 0.0, event.down + 0.0)
    elif isinstance(event, Displacement):
        state[0, i] += event.dx
        state[1, i] += event.dy
        state[2, i] += event.dz
        state[3, i] = wrap_angle(float(state[3, i]) + event.dpsi)
    elif isinstance(event, PositionNoise):
        noise[:, i] = (event.x, event.y, event.z, event.psi)


def _add_noise(pose: np.ndarray, noise: np.ndarray, noisy: list[int], rngs) -> None:
    """sitl/sensors.py's noise, drawn lane by lane from each lane's own generator."""
    for i in noisy:
        g = rngs[i].gauss
        nx, ny, nz, npsi = (float(v) for v in noise[:, i])
        if nx:
            pose[0, i] += g(0.0, nx)
        if ny:
            pose[1, i] += g(0.0, ny)
        if nz:
            pose[2, i] += g(0.0, nz)
        if npsi:
            pose[3, i] = wrap_angle(float(pose[3, i]) + g(0.0, npsi))
