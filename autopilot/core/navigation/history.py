"""The short past of the translational filters, for fusing a fix at the time it was measured.

An acoustic fix arrives 0.1-2 s after it was measured. It is fused at its measurement time by
re-propagation (the "fusion time horizon" idea of ArduPilot's EKF3, done as Larsen et al.,
"Incorporation of time delayed measurements in a discrete-time Kalman filter", CDC 1998,
call the exact but costly way): the state at t_meas is rebuilt from the last event before it
and the IMU inputs since, the fix is fused there, and every later update is redone in order.

Redoing it costs one step per event, not per tick: the filters are linear with known inputs,
so a trajectory that starts from a corrected state differs from the old one by the correction
alone, carried by the transition F(dt): x_new = x_old + F(dt) (x_new - x_old)(earlier). The
covariance is propagated by F(dt) P F' + Q(dt), which the exact discretisations make equal to
the many tick steps it stands for. Each later update is re-fused with the same measurement and
noise (the heading it was rotated with is not revisited) and without re-gating: its verdict
stands. A checkpoint every CHECKPOINT_S keeps the gaps between events short.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from operator import add, sub

from autopilot.core.navigation.horizontal import HorizontalFilter
from autopilot.core.navigation.vertical import VerticalFilter

CHECKPOINT_S = 0.25
"""Longest stretch of ticks without a stored state: bounds the inputs replayed for t_meas."""

CHECKPOINT, DEPTH, DVL, GPS, USBL = "checkpoint", "depth", "dvl", "gps", "usbl"

State = tuple[float, float, float, float, float, float, float]
"""xn, vn, xe, ve, z, w, heave bias."""
Covariance = tuple[float, float, float, float, float, float, float, float, float]
"""Horizontal p00, p01, p11, then vertical p00, p01, p02, p11, p12, p22."""


@dataclass(slots=True, init=False)
class Event:
    """One update of the translational filters: when, what (kind and its measurement tuple,
    noise included), the state before and after it and the covariance after it. Its own
    ``__init__``, built natively when compiled, as the frequent readings' (one event per
    depth reading and checkpoint)."""

    t: float
    kind: str
    measurement: tuple[float, ...]
    before: State
    after: State
    covariance: Covariance

    def __init__(
        self, t: float, kind: str, measurement: tuple[float, ...], before: State, after: State,
        covariance: Covariance,
    ) -> None:  # fmt: skip
        self.t = t
        self.kind = kind
        self.measurement = measurement
        self.before = before
        self.after = after
        self.covariance = covariance


def state_of(h: HorizontalFilter, v: VerticalFilter) -> State:
    return (h.xn, h.vn, h.xe, h.ve, v.z, v.w, v.bias)


def covariance_of(h: HorizontalFilter, v: VerticalFilter) -> Covariance:
    return (h.p00, h.p01, h.p11, v.p00, v.p01, v.p02, v.p11, v.p12, v.p22)


def load(h: HorizontalFilter, v: VerticalFilter, x: State, p: Covariance) -> None:
    h.xn, h.vn, h.xe, h.ve, v.z, v.w, v.bias = x
    h.p00, h.p01, h.p11, v.p00, v.p01, v.p02, v.p11, v.p12, v.p22 = p
    h.tau = v.tau = 0.0


def innovate(
    kind: str, m: tuple[float, ...], h: HorizontalFilter, v: VerticalFilter
) -> tuple[tuple[float, ...], float, float, float]:
    """(innovation, NIS, horizontal S, vertical S) of a measurement against the filters."""
    if kind == DEPTH:
        e = m[0] - v.z
        sv = v.p00 + m[1]
        return (e,), e * e / sv, 0.0, sv
    if kind == GPS:
        en, ee = m[0] - h.xn, m[1] - h.xe
        sh = h.p00 + m[2]
        return (en, ee), (en * en + ee * ee) / sh, sh, 0.0
    if kind == DVL:
        en, ee, ew = m[0] - h.vn, m[1] - h.ve, m[2] - v.w
        sh, sv = h.p11 + m[3], v.p11 + m[4]
        return (en, ee, ew), (en * en + ee * ee) / sh + ew * ew / sv, sh, sv
    en, ee, ez = m[0] - h.xn, m[1] - h.xe, m[2] - v.z
    sh, sv = h.p00 + m[3], v.p00 + m[4]
    return (en, ee, ez), (en * en + ee * ee) / sh + ez * ez / sv, sh, sv


def fold(
    kind: str, e: tuple[float, ...], sh: float, sv: float, h: HorizontalFilter, v: VerticalFilter
) -> None:
    """Apply the innovation ``e`` of ``innovate`` to the filters."""
    if kind == DEPTH:
        v.apply_depth(e[0], sv)
    elif kind == GPS:
        h.apply_position(e[0], e[1], sh)
    elif kind == DVL:
        h.apply_velocity(e[0], e[1], sh)
        v.apply_velocity(e[2], sv)
    elif kind == USBL:
        h.apply_position(e[0], e[1], sh)
        v.apply_depth(e[2], sv)


class History:
    """Events and per-tick inputs of the last ``span`` seconds (and one event before them)."""

    def __init__(self, span: float) -> None:
        self.span = span
        self.events: deque[Event] = deque()
        self.inputs: deque[tuple[float, float, float, float, float]] = deque()
        """(t at the step's end, dt, an, ae, heave a) of every predict step."""
        self.q_a = self.q_b = 0.0
        """Process noise densities squared (acceleration, heave bias), set by the owner."""
        self._scratch_h = HorizontalFilter()
        self._scratch_v = VerticalFilter()

    def clear(self, t: float, h: HorizontalFilter, v: VerticalFilter) -> None:
        self.events.clear()
        self.inputs.clear()
        self.checkpoint(t, h, v)

    def checkpoint(self, t: float, h: HorizontalFilter, v: VerticalFilter) -> None:
        """Store the state and covariance (in sync) at t."""
        x = state_of(h, v)
        self.events.append(Event(t, CHECKPOINT, (), x, x, covariance_of(h, v)))
        self._prune(t)

    def record(
        self, t: float, kind: str, m: tuple[float, ...], before: State,
        h: HorizontalFilter, v: VerticalFilter,
    ) -> None:  # fmt: skip
        self.events.append(Event(t, kind, m, before, state_of(h, v), covariance_of(h, v)))
        self._prune(t)

    def oldest(self) -> float:
        return self.events[0].t

    def _prune(self, t: float) -> None:
        horizon = t - self.span
        events, inputs = self.events, self.inputs
        while len(events) > 1 and events[1].t <= horizon:
            events.popleft()
        start = events[0].t
        while inputs and inputs[0][0] <= start:
            inputs.popleft()

    def state_at(self, t: float) -> tuple[HorizontalFilter, VerticalFilter, int]:
        """Scratch filters holding the state at ``t`` (oldest() <= t <= now), and the index of
        the first event after ``t``."""
        events = self.events
        j = len(events) - 1
        while events[j].t > t:
            j -= 1
        base = events[j]
        h, v = self._scratch_h, self._scratch_v
        load(h, v, base.after, base.covariance)
        q_a, q_b = self.q_a, self.q_b
        for t_end, dt, an, ae, az in self.inputs:
            if t_end <= base.t:
                continue
            step = dt if t_end <= t else t - (t_end - dt)
            if step > 0.0:
                h.predict(an, ae, step)
                v.predict(az, step)
            if t_end >= t:
                break
        h.sync(q_a)
        v.sync(q_a, q_b)
        return h, v, j + 1

    def insert_and_replay(
        self, index: int, event: Event, h_live: HorizontalFilter, v_live: VerticalFilter,
        now: float,
    ) -> None:  # fmt: skip
        """Insert the fused ``event`` (its scratch filters already hold the state after it)
        at ``index``, redo every later event and bring the live filters to the new estimate."""
        events = self.events
        events.insert(index, event)
        h, v = self._scratch_h, self._scratch_v
        q_a, q_b = self.q_a, self.q_b
        before_fix = event.before
        d = tuple(map(sub, event.after, before_fix))
        t_prev = event.t
        for k in range(index + 1, len(events)):
            ev = events[k]
            _propagate_correction(h, v, d, ev.t - t_prev, q_a, q_b)
            x_old = ev.after
            before = tuple(map(add, ev.before, state_of(h, v)))
            load(h, v, before, covariance_of(h, v))
            if ev.kind != CHECKPOINT:
                e, _, sh, sv = innovate(ev.kind, ev.measurement, h, v)
                fold(ev.kind, e, sh, sv, h, v)
            ev.before, ev.after, ev.covariance = before, state_of(h, v), covariance_of(h, v)
            d = tuple(map(sub, ev.after, x_old))
            t_prev = ev.t
        _propagate_correction(h, v, d, now - t_prev, q_a, q_b)
        live = tuple(map(add, state_of(h_live, v_live), state_of(h, v)))
        load(h_live, v_live, live, covariance_of(h, v))


def _propagate_correction(
    h: HorizontalFilter, v: VerticalFilter, d: tuple[float, ...], dt: float, q_a: float, q_b: float
) -> None:
    """Scratch filters hold the correction ``d`` carried over dt, and their covariance is
    propagated over dt (F d is the free response: no input)."""
    h.xn, h.vn, h.xe, h.ve, v.z, v.w, v.bias = d
    if dt > 0.0:
        h.predict(0.0, 0.0, dt)
        v.predict(0.0, dt)
        h.sync(q_a)
        v.sync(q_a, q_b)
