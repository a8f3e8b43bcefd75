"""Thruster failure detection from the observers' disturbance estimates.

An extended state observer lumps everything its axis model leaves out into the total
disturbance, a lost thruster included: when thruster i delivers only (1 - k) of its command
u_i, the disturbance estimate (in generalised-force units, z3 / b0, in the body frame) moves by
about -k B_i u_i, B_i being the thruster's allocation column. The monitor keeps a slow baseline
of the disturbance (a steady current or a mass error is not a fault) and, over a sliding
window, fits for each thruster the k that best explains the residual (disturbance minus
baseline) as -k B_i u_i. A thruster is convicted when its fit explains most of the residual,
k says most of its thrust is gone, the thruster was commanded enough for its absence to show,
and all of that lasts for a hold time. The horizontal force has two baselines, in the body
frame (the vehicle's own drag) and in the earth frame (a current's pull while turning), and
the residual is taken against whichever explains more.

What sets a thruster's signature apart from an ordinary disturbance is its shape: a horizontal
thruster pushes along its own line of action at its own offset from the centre, so its loss is
a force and a yaw moment in a fixed ratio. The fit weighs force and moment so that each is half
of every signature: a pure force (a current, drag) or a pure moment explains at most half of
it. Turning or changing speed through the water changes drag and yaw damping together, faster
than any baseline follows, so no verdict is given while the reference does either (a planned
manoeuvre), nor for a settling time after it (20 s: in a cross-current the new speed shifts
drag and the Munk moment together, a pair that can pass for a thruster's signature until the
baseline has followed).

Thrusters whose column is parallel to another's (the four vertical ones of the bundled vehicle,
which act alike in 4 DOF) cannot be told apart, nor their loss from a heave disturbance: they
are not watched. The observer already compensates a dead vertical thruster as a heave
disturbance, and the three left give the same 450 N whether the dead one stays in the
allocation or not. Nor is a thruster convicted whose loss would leave the rest unable to
produce every force (after a first horizontal failure, the other three): dropping it could not
help.

Pure and cheap: the monitor samples the commands and the estimates once per period (0.1 s) and
fits on running sums over the window; on the other ticks it costs one call (``due``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from autopilot.core.allocation import ThrusterGeometry
from autopilot.core.defaults import (
    FAULT_ACCELERATION,
    FAULT_BASELINE_TIME,
    FAULT_EXPLAINED,
    FAULT_HOLD,
    FAULT_K_MAX,
    FAULT_K_MIN,
    FAULT_MIN_THRUST,
    FAULT_PERIOD,
    FAULT_RESPONSE_TIME,
    FAULT_SETTLE,
    FAULT_SMOOTHING,
    FAULT_TURN_RATE,
    FAULT_WARMUP,
    FAULT_WINDOW,
)
from autopilot.core.trajectory import ReferenceSample

PARALLEL_COS = 0.999
"""Two columns at least this aligned (either sign) act alike: neither can be isolated."""


@dataclass(frozen=True)
class MonitorSettings:
    """Tuning of the monitor; autopilot/defaults.py says why each default is what it is."""

    period: float = FAULT_PERIOD
    window: float = FAULT_WINDOW
    baseline_time: float = FAULT_BASELINE_TIME
    response_time: float = FAULT_RESPONSE_TIME
    smoothing: float = FAULT_SMOOTHING
    k_min: float = FAULT_K_MIN
    k_max: float = FAULT_K_MAX
    explained: float = FAULT_EXPLAINED
    min_thrust: float = FAULT_MIN_THRUST
    hold: float = FAULT_HOLD
    warmup: float = FAULT_WARMUP
    settle: float = FAULT_SETTLE
    turn_rate: float = FAULT_TURN_RATE
    acceleration: float = FAULT_ACCELERATION


@dataclass(frozen=True)
class ThrusterFit:
    """One thruster's fit over the window: the lost fraction k, the share of the residual it
    explains (0..1), and the RMS of its (filtered) command, N."""

    k: float
    explained: float
    thrust_rms: float


@dataclass(frozen=True)
class ThrusterFailure:
    """A thruster the monitor convicted: its index (the actuator channel, from 0), the time,
    and the fit that convicted it."""

    index: int
    t: float
    k: float
    explained: float


class ThrusterMonitor:
    """Decides, tick by tick, whether a thruster has failed (see the module docstring).

    Each control tick: ``due()``, and when it says so ``sample(...)`` with the commanded thrust
    of every thruster (N) and the disturbance estimate in body-frame generalised-force units
    (``update`` does both). A ``ThrusterFailure`` comes back on the sample a thruster is
    convicted. After a conviction the monitor starts afresh (the allocation changes, and with
    it every command) and watches what is left.
    """

    def __init__(
        self,
        thrusters: Sequence[ThrusterGeometry],
        h: float,
        settings: MonitorSettings | None = None,
    ) -> None:
        if not h > 0.0:
            raise ValueError("the control period h must be positive")
        s = settings or MonitorSettings()
        self.settings = s
        self.thrusters = tuple(thrusters)
        n = len(self.thrusters)
        self.ticks_per_sample = max(1, round(s.period / h))
        """Control ticks per sample: ``due`` says yes once in so many."""
        period = self.ticks_per_sample * h
        self._window_n = max(2, round(s.window / period))
        self._hold_n = max(1, round(s.hold / period))
        self._warmup_n = max(self._window_n, round(s.warmup / period))
        self._settle_n = max(self._window_n, round(s.settle / period))
        self._baseline_n = max(1, round(s.baseline_time / period))
        self._g = _lag_gain(period, s.response_time)
        self._f = _lag_gain(period, s.smoothing)
        self._scale, self._axes, self._cols = _scaled_columns(self.thrusters)
        self._col2 = [sum(c * c for c in col) for col in self._cols]
        self._weights = []
        """Per thruster: w with (scaled residual) . (scaled column) = sum(res[a] * w[a])."""
        for t, axes, col in zip(self.thrusters, self._axes, self._cols, strict=True):
            w = [0.0, 0.0, 0.0, 0.0]
            for a, c in zip(axes, col, strict=True):
                w[a] = c / self._scale[int(t.vertical)][a]
            self._weights.append(tuple(w))
        self._energy_weights = [
            tuple(1.0 / (k * k) if k > 0.0 else 0.0 for k in scale) for scale in self._scale
        ]
        """Per group (horizontal, vertical): 1 / scale^2 of each axis it acts on, else 0."""
        self._isolable = _isolable(self.thrusters)
        self.failed = [False] * n
        self.watched: list[bool] = []
        self._refresh_watched()
        self.restart()

    def _refresh_watched(self) -> None:
        """Watch the isolable healthy thrusters whose loss the others can make up for."""
        cols = np.array([t.column for t in self.thrusters], dtype=float)
        healthy = np.array([not f for f in self.failed])
        rank = np.linalg.matrix_rank(cols[healthy]) if healthy.any() else 0
        watched = []
        for i in range(len(self.thrusters)):
            ok = self._isolable[i] and healthy[i]
            if ok:
                rest = healthy.copy()
                rest[i] = False
                ok = bool(rest.any()) and np.linalg.matrix_rank(cols[rest]) == rank
            watched.append(ok)
        self.watched = watched
        self._watch_list = [
            (i, int(self.thrusters[i].vertical), self._weights[i], self._col2[i])
            for i in range(len(self.thrusters))
            if watched[i]
        ]
        """(index, group, residual weights, |scaled column|^2) of each watched thruster."""
        groups = sorted({group for _, group, _, _ in self._watch_list})
        self._watched_groups = [(group, self._energy_weights[group]) for group in groups]
        """(group, its axis weights) of the groups with a watched thruster."""

    # -- state ----------------------------------------------------------------------------

    def restart(self) -> None:
        """Forget the windows and the baseline (after a conviction, or when the loops stop
        flying): the monitor watches again once it has warmed up. Convictions are kept.

        The windows are preallocated rings of floats: a sample allocates no container, which
        keeps the garbage collector out of the control loop."""
        n = len(self.thrusters)
        m = len(self._watch_list)
        w = self._window_n
        self._tick = 0
        self._samples = 0
        self._steady = 0
        self._slot = 0
        self._response = [0.0] * n
        self._command = [0.0] * n
        self._disturbance = [0.0, 0.0, 0.0, 0.0]
        self._res = [0.0, 0.0, 0.0, 0.0]
        self._baseline = [0.0] * 6
        self._baselines = [[0.0] * 6 for _ in range(w + 1)]
        """Ring of the last window + 1 baselines; the oldest is the one from before the window."""
        self._ring_rp = [[0.0] * w for _ in range(m)]
        self._ring_pp = [[0.0] * w for _ in range(m)]
        self._ring_rr = [[0.0] * w, [0.0] * w]
        self._s_rp = [0.0] * m
        self._s_pp = [0.0] * m
        self._s_rr = [0.0, 0.0]
        self._candidate = -1
        self._held = 0
        self._fit_k = [math.nan] * n
        self._fit_explained = [math.nan] * n
        self._fit_pp = [math.nan] * n

    @property
    def fits(self) -> list[ThrusterFit | None]:
        """Each thruster's fit at the last verdict (None: not watched, or nothing to fit)."""
        return [
            None if math.isnan(k) else ThrusterFit(k, e, math.sqrt(pp))
            for k, e, pp in zip(self._fit_k, self._fit_explained, self._fit_pp, strict=True)
        ]

    def clear(self) -> None:
        """Every thruster healthy again (a re-arm or a restart clears the convictions)."""
        self.failed = [False] * len(self.thrusters)
        self._refresh_watched()
        self.restart()

    # -- the tick ---------------------------------------------------------------------------

    def due(self) -> bool:
        """Count one control tick; True when the monitor wants this tick's ``sample``.

        The monitor samples once per period (0.1 s): the observers' estimates are already
        smooth (a triple pole at w0), and the per-tick cost stays one call.
        """
        self._tick += 1
        if self._tick < self.ticks_per_sample:
            return False
        self._tick = 0
        return True

    def update(
        self,
        t: float,
        thrust: Sequence[float],
        disturbance: Sequence[float],
        heading: float,
        reference: ReferenceSample | None = None,
    ) -> ThrusterFailure | None:
        """One control tick: ``due`` and, when due, ``sample``."""
        return self.sample(t, thrust, disturbance, heading, reference) if self.due() else None

    def sample(
        self,
        t: float,
        thrust: Sequence[float],
        disturbance: Sequence[float],
        heading: float,
        reference: ReferenceSample | None = None,
    ) -> ThrusterFailure | None:
        """Fold in one sample; a ThrusterFailure when a thruster is convicted, else None.

        ``thrust``: the command of every thruster, N. ``disturbance``: the disturbance estimate
        in body-frame generalised-force units (X, Y, Z in N, N in N m). ``heading`` (rad) lets
        the baseline of the horizontal force be kept in the earth frame too, where a current's
        pull stays put while the vehicle turns. ``reference``: what the loops track; no verdict
        while a planned turn or speed change is in the window.
        """
        watch = self._watch_list
        if not watch:
            return None
        self._samples += 1
        first = self._samples == 1
        # The commands go through the lag a lost thrust takes to reach the estimate; then both
        # sides of r = -k B_i g get the same smoothing, which the relation survives.
        g, f = self._g, self._f
        resp, cmd, dist = self._response, self._command, self._disturbance
        if first:
            resp[:] = thrust
            cmd[:] = thrust
            dist[:] = disturbance
        for a in range(4):
            dist[a] += f * (disturbance[a] - dist[a])
        res = self._residual(heading, first)
        # the window: a ring of per-sample products, and their running sums
        slot = self._slot
        self._slot = (slot + 1) % self._window_n
        s_rp, s_pp, s_rr = self._s_rp, self._s_pp, self._s_rr
        r0, r1, r2, r3 = res
        for group, (q0, q1, q2, q3) in self._watched_groups:
            total = r0 * r0 * q0 + r1 * r1 * q1 + r2 * r2 * q2 + r3 * r3 * q3
            ring = self._ring_rr[group]
            s_rr[group] += total - ring[slot]
            ring[slot] = total
        ring_rp, ring_pp = self._ring_rp, self._ring_pp
        for j, (i, _, (w0, w1, w2, w3), _) in enumerate(watch):
            r = resp[i] + g * (thrust[i] - resp[i])
            resp[i] = r
            u = cmd[i] = cmd[i] + f * (r - cmd[i])
            proj = (r0 * w0 + r1 * w1 + r2 * w2 + r3 * w3) * u
            uu = u * u
            s_rp[j] += proj - ring_rp[j][slot]
            s_pp[j] += uu - ring_pp[j][slot]
            ring_rp[j][slot] = proj
            ring_pp[j][slot] = uu
        # a planned turn or horizontal speed change: turning or speeding up through the water
        # changes drag and yaw damping together, faster than any baseline follows
        st = self.settings
        if reference is not None and (
            abs(reference.vel[3]) > st.turn_rate
            or reference.acc[0] ** 2 + reference.acc[1] ** 2 > st.acceleration**2
        ):
            self._steady = 0
        else:
            self._steady += 1
        if self._samples < self._warmup_n or self._steady < self._settle_n:
            self._candidate, self._held = -1, 0
            return None
        return self._judge(t)

    def _residual(self, heading: float, first: bool) -> list[float]:
        """Disturbance minus the baseline from before the window began.

        The horizontal force has two baselines, one in the body frame (the vehicle's own drag
        turns with it) and one in the earth frame (a current's pull does not); the residual is
        the smaller of the two, the more innocent explanation.
        """
        c, s = math.cos(heading), math.sin(heading)
        X, Y, Z, N = self._disturbance
        base = self._baseline
        if first:
            base[:] = (X, Y, c * X - s * Y, s * X + c * Y, Z, N)
        else:
            w = 1.0 / min(self._samples, self._baseline_n)  # a plain mean while warming up
            base[0] += w * (X - base[0])
            base[1] += w * (Y - base[1])
            base[2] += w * (c * X - s * Y - base[2])
            base[3] += w * (s * X + c * Y - base[3])
            base[4] += w * (Z - base[4])
            base[5] += w * (N - base[5])
        ring = self._baselines
        k = (self._samples - 1) % len(ring)
        ring[k][:] = base
        bu, bv, bx, by, bz, bn = ring[0 if self._samples < len(ring) else (k + 1) % len(ring)]
        du, dv = X - bu, Y - bv
        ex, ey = X - (c * bx + s * by), Y - (c * by - s * bx)
        if ex * ex + ey * ey < du * du + dv * dv:
            du, dv = ex, ey
        res = self._res
        res[0], res[1], res[2], res[3] = du, dv, Z - bz, N - bn
        return res

    def _judge(self, t: float) -> ThrusterFailure | None:
        s = self.settings
        n_win = min(self._samples, self._window_n)
        min_pp = n_win * s.min_thrust * s.min_thrust
        best, best_k, best_explained = -1, 0.0, 0.0
        fit_k, fit_e, fit_pp = self._fit_k, self._fit_explained, self._fit_pp
        for j, (i, group, _, col2) in enumerate(self._watch_list):
            pp, rr, rp = self._s_pp[j], self._s_rr[group], self._s_rp[j]
            if pp <= 0.0 or rr <= 0.0:
                fit_k[i] = fit_e[i] = fit_pp[i] = math.nan
                continue
            k = -rp / (col2 * pp)
            explained = min(1.0, rp * rp / (col2 * pp * rr))
            fit_k[i], fit_e[i], fit_pp[i] = k, explained, pp / n_win
            if (
                pp >= min_pp
                and s.k_min <= k <= s.k_max
                and explained >= s.explained
                and explained > best_explained
            ):
                best, best_k, best_explained = i, k, explained
        if best < 0:
            self._candidate, self._held = -1, 0
            return None
        if best == self._candidate:
            self._held += 1
        else:
            self._candidate, self._held = best, 1
        if self._held < self._hold_n:
            return None
        self.failed[best] = True
        self._refresh_watched()
        self.restart()
        return ThrusterFailure(best, t, best_k, best_explained)


def _lag_gain(step: float, time_constant: float) -> float:
    """Gain of a discrete first-order lag with ``time_constant``, sampled every ``step``."""
    return 1.0 - math.exp(-step / time_constant) if time_constant > 0.0 else 1.0


def _isolable(thrusters: Sequence[ThrusterGeometry]) -> list[bool]:
    """Thrusters whose column no other thruster's column is parallel to."""
    cols = [t.column for t in thrusters]
    norms = [math.sqrt(sum(c * c for c in col)) for col in cols]
    out = []
    for i, ci in enumerate(cols):
        alone = norms[i] > 0.0
        for j, cj in enumerate(cols):
            if alone and j != i and norms[j] > 0.0:
                cos = sum(a * b for a, b in zip(ci, cj, strict=True)) / (norms[i] * norms[j])
                alone = abs(cos) < PARALLEL_COS
        out.append(alone)
    return out


def _scaled_columns(
    thrusters: Sequence[ThrusterGeometry],
) -> tuple[list[list[float]], list[tuple[int, ...]], list[tuple[float, ...]]]:
    """Axis scales per group (horizontal, vertical); per thruster the axes its group acts on
    and its column on them in scaled units.

    In scaled units the horizontal force (X and Y together), Z and the yaw moment N each have
    unit RMS over the group's columns: a horizontal thruster's signature is then half force,
    half moment, and neither a pure force nor a pure moment explains more than half of it.
    """
    scales = []
    for vertical in (False, True):
        group = [t.column for t in thrusters if t.vertical == vertical]
        n = max(1, len(group))
        force = math.sqrt(sum(c[0] ** 2 + c[1] ** 2 for c in group) / n)
        z = math.sqrt(sum(c[2] ** 2 for c in group) / n)
        moment = math.sqrt(sum(c[3] ** 2 for c in group) / n)
        scales.append([force, force, z, moment])
    axes_of, cols = [], []
    for t in thrusters:
        scale = scales[int(t.vertical)]
        axes = tuple(a for a in range(4) if scale[a] > 0.0)
        axes_of.append(axes)
        cols.append(tuple(t.column[a] / scale[a] for a in axes))
    return scales, axes_of, cols
