"""What a recording says about a run: topic health, tracking and estimation errors, effort.

Samples of two topics are matched by simulation time t (nearest sample within half a period),
never by position in the file. Errors count only while the vehicle is armed (when ``status``
is recorded): a disarmed vehicle is not tracking anything.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from auvlink.metrics import error_stats
from groundstation.logreview.reader import LogData, Series, read_log

AXES = ("x", "y", "z", "psi")
FORCES = ("X", "Y", "Z", "N")
TOLERANCES = {"x": 0.1, "y": 0.1, "z": 0.1, "psi": math.radians(2.0)}
GAP_FACTOR = 2.5
SUMMARY_TOPICS = ("sim/truth", "nav/estimate", "control/setpoint", "control/command", "status")

# (name, reference topic, measured topic): error = reference - measured
ERROR_PAIRS = (
    ("tracking (setpoint - truth)", "control/setpoint", "sim/truth"),
    ("tracking (setpoint - estimate)", "control/setpoint", "nav/estimate"),
    ("estimation (estimate - truth)", "nav/estimate", "sim/truth"),
)


@dataclass(frozen=True)
class TopicStats:
    """Counts, rate and gaps of one topic, in simulation time (``sim_time`` False: the topic
    has no t, and these are receive times)."""

    key: str
    count: int
    sim_time: bool
    first_t: float
    last_t: float
    rate_hz: float
    max_gap_s: float
    gaps: int


@dataclass(frozen=True)
class AxisError:
    """One axis' error: RMS, max |e| and IAE over the armed samples; settling per metrics."""

    axis: str
    samples: int
    rms: float
    max: float
    iae: float
    settling_s: float
    settled_rms: float


@dataclass(frozen=True)
class ErrorTable:
    """The four axes' errors of one (reference, measured) pair."""

    name: str
    axes: tuple[AxisError, ...]


@dataclass(frozen=True)
class Effort:
    """Control effort and saturation from ``control/command``."""

    force_rms: dict[str, float]
    force_max: dict[str, float]
    thrust_mean_abs: float
    thrust_max_abs: float
    saturated_s: float
    saturated_fraction: float


@dataclass(frozen=True)
class Event:
    """A change seen in ``status``: mode, arming, mission item, failsafe."""

    t: float
    text: str


@dataclass(frozen=True)
class LoopTiming:
    """Control-loop timing as the autopilot reported it (wall clock)."""

    p50_ms: float
    p99_max_ms: float
    overruns: int


@dataclass
class LogSummary:
    """Everything ``log summary`` prints; ``to_dict`` gives the same as plain data."""

    path: str
    finished: bool
    problems: list[str]
    metadata: dict[str, dict[str, str]]
    duration_s: float
    messages: int
    topics: list[TopicStats]
    errors: list[ErrorTable] = field(default_factory=list)
    effort: Effort | None = None
    timing: LoopTiming | None = None
    events: list[Event] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain data for JSON (non-finite floats as None)."""
        return _finite(asdict(self))


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def topic_stats(s: Series) -> TopicStats:
    """Rate from the median period; a gap is a step over GAP_FACTOR periods."""
    t = s.t[np.isfinite(s.t)]
    if t.size < 2:
        first = float(t[0]) if t.size else math.nan
        return TopicStats(s.key, len(s), s.sim_time, first, first, math.nan, math.nan, 0)
    dt = np.diff(t)
    period = float(np.median(dt))
    span = float(t[-1] - t[0])
    gaps = int(np.count_nonzero(dt > GAP_FACTOR * period)) if period > 0 else 0
    rate = (t.size - 1) / span if span > 0 else math.nan
    return TopicStats(
        s.key, len(s), s.sim_time, float(t[0]), float(t[-1]), rate, float(dt.max()), gaps
    )


def match_by_time(ta: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (ia, ib) of samples at the same time: nearest within half a period."""
    if ta.size == 0 or tb.size == 0:
        return np.zeros(0, int), np.zeros(0, int)
    periods = [float(np.median(np.diff(t))) for t in (ta, tb) if t.size > 1]
    tol = 0.5 * min(periods) if periods else 1e-9
    j = np.clip(np.searchsorted(tb, ta), 1, max(tb.size - 1, 1))
    left = np.maximum(j - 1, 0)
    right = np.minimum(j, tb.size - 1)
    nearest = np.where(np.abs(tb[left] - ta) <= np.abs(tb[right] - ta), left, right)
    ok = np.abs(tb[nearest] - ta) <= max(tol, 1e-9)
    return np.flatnonzero(ok), nearest[ok]


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    return -((-angle + np.pi) % (2 * np.pi) - np.pi)


def armed_mask(log: LogData, t: np.ndarray) -> np.ndarray:
    """True where the vehicle was armed at t (the last status before t); all True if unknown."""
    status = log.topic("status")
    if status is None or not len(status) or "armed" not in status.columns:
        return np.ones(t.size, bool)
    i = np.searchsorted(status.t, t, side="right") - 1
    armed = status.columns["armed"] > 0.5
    return (i >= 0) & armed[np.clip(i, 0, None)]


def error_series(
    log: LogData, ref_topic: str, meas_topic: str
) -> tuple[np.ndarray, dict[str, np.ndarray]] | None:
    """``ref - meas`` per axis (psi wrapped) at the matched samples taken while armed: the
    times and one error array per axis (NaN where a sample lacks the axis); None if either
    topic is missing."""
    ref, meas = log.topic(ref_topic), log.topic(meas_topic)
    if ref is None or meas is None:
        return None
    ia, ib = match_by_time(ref.t, meas.t)
    armed = armed_mask(log, ref.t[ia])
    ia, ib = ia[armed], ib[armed]
    errors = {}
    for axis in AXES:
        e = ref.col(axis)[ia] - meas.col(axis)[ib]
        errors[axis] = wrap(e) if axis == "psi" else e
    return ref.t[ia], errors


def error_table(log: LogData, name: str, ref_topic: str, meas_topic: str) -> ErrorTable | None:
    """Per-axis error of ``ref - meas`` over matched, armed samples."""
    series = error_series(log, ref_topic, meas_topic)
    if series is None:
        return None
    t, errors = series
    axes = []
    for axis in AXES:
        ok = np.isfinite(errors[axis])
        axes.append(axis_error(axis, t[ok], errors[axis][ok]))
    return ErrorTable(name, tuple(axes))


def axis_error(axis: str, t: np.ndarray, e: np.ndarray) -> AxisError:
    """Statistics of one axis' error samples."""
    if t.size == 0:
        return AxisError(axis, 0, math.nan, math.nan, math.nan, math.nan, math.nan)
    stats = error_stats(t, e, TOLERANCES[axis], float(t[0]))
    rms = float(np.sqrt(np.mean(e**2)))
    return AxisError(
        axis, int(t.size), rms, float(np.max(np.abs(e))), stats.iae, stats.settling, stats.rms
    )


def effort(command: Series | None) -> Effort | None:
    """Force RMS/max per axis, thruster usage and time in saturation."""
    if command is None or len(command) < 1:
        return None
    force_rms, force_max = {}, {}
    for name in FORCES:
        f = command.col(name)
        f = f[np.isfinite(f)]
        force_rms[name] = float(np.sqrt(np.mean(f**2))) if f.size else math.nan
        force_max[name] = float(np.max(np.abs(f))) if f.size else math.nan
    thrust = command.columns.get("thrust")
    if thrust is not None and thrust.size:
        a = np.abs(thrust)
        mean_abs, max_abs = float(np.nanmean(a)), float(np.nanmax(a))
    else:
        mean_abs = max_abs = math.nan
    sat = command.col("saturated") > 0.5
    dt = np.diff(command.t, append=command.t[-1])
    total = float(command.t[-1] - command.t[0])
    sat_s = float(np.sum(dt[sat]))
    return Effort(force_rms, force_max, mean_abs, max_abs, sat_s, sat_s / total if total > 0 else 0)


def status_events(status: Series | None) -> list[Event]:
    """Mode changes, arming, mission item and failsafe changes, in time order."""
    if status is None or not len(status):
        return []
    t = status.t
    events: list[tuple[float, int, str]] = []

    def changes(name: str, text) -> None:
        col = status.columns.get(name)
        if col is None or col.ndim != 1:  # e.g. failed_thrusters with never a name in it
            return
        changed = np.flatnonzero(col[1:] != col[:-1]) + 1
        if col.dtype != object:
            changed = changed[~(np.isnan(col[changed]) & np.isnan(col[changed - 1]))]
        for i in [0, *changed.tolist()]:
            message = text(col[i], col[i - 1] if i else None)
            if message:
                events.append((float(t[i]), len(events), message))

    changes("mode", lambda v, old: f"mode {old} -> {v}" if old is not None else f"mode {v}")
    changes("armed", lambda v, old: "armed" if v > 0.5 else ("disarmed" if old is not None else ""))
    changes(
        "mission_seq",
        lambda v, old: f"mission item {int(v)}" if np.isfinite(v) and v >= 0 else "",
    )
    changes(
        "failsafe", lambda v, old: f"failsafe {v}" if v else ("failsafe cleared" if old else "")
    )
    changes(
        "failed_thrusters",
        lambda v, old: f"thrusters found failed: {v}" if v else ("failures cleared" if old else ""),
    )
    return [Event(t, text) for t, _, text in sorted(events)]


def loop_timing(status: Series | None) -> LoopTiming | None:
    """Median period and worst p99 the autopilot reported; final overrun count."""
    if status is None or "loop_p50_ms" not in status.columns:
        return None
    p50, p99, over = (status.col(c) for c in ("loop_p50_ms", "loop_p99_ms", "overruns"))
    finite_over = over[np.isfinite(over)]
    return LoopTiming(
        float(np.nanmedian(p50)) if np.isfinite(p50).any() else math.nan,
        float(np.nanmax(p99)) if np.isfinite(p99).any() else math.nan,
        int(finite_over.max()) if finite_over.size else 0,
    )


def summarize_log(log: LogData) -> LogSummary:
    """The summary of an already read log."""
    topics = [topic_stats(s) for s in log.series.values()]
    sim = [ts for ts, s in zip(topics, log.series.values(), strict=True) if s.sim_time]
    firsts = [ts.first_t for ts in sim if math.isfinite(ts.first_t)]
    lasts = [ts.last_t for ts in sim if math.isfinite(ts.last_t)]
    duration = max(lasts) - min(firsts) if firsts else 0.0
    errors = [e for pair in ERROR_PAIRS if (e := error_table(log, *pair)) is not None]
    status = log.topic("status")
    return LogSummary(
        path=str(log.path),
        finished=log.finished,
        problems=list(log.problems),
        metadata=log.metadata,
        duration_s=duration,
        messages=log.message_count,
        topics=topics,
        errors=errors,
        effort=effort(log.topic("control/command")),
        timing=loop_timing(status),
        events=status_events(status),
    )


def summarize(path: str | Path) -> LogSummary:
    """Read what the summary needs (not the disturbance estimates) and summarise it.

    Topic counts cover every topic; only the decoded ones contribute to the statistics.
    """
    return summarize_log(read_log(path, SUMMARY_TOPICS))


def _num(x: float, digits: int = 3) -> str:
    return f"{x:.{digits}f}" if math.isfinite(x) else "-"


METADATA_VALUE_CHARS = 60
"""Longer metadata values (a vehicle file's text, a long command line) are shown as a length."""


def format_summary(s: LogSummary, max_events: int = 40) -> str:
    """The summary as text for a terminal."""
    lines = [f"{s.path}: {s.messages} messages, {_num(s.duration_s, 1)} s of simulation time"]
    if not s.finished:
        lines.append("  (file not finished: damage is listed on stderr)")
    for name, data in s.metadata.items():
        shown = ", ".join(
            f"{k}={v}" if len(str(v)) <= METADATA_VALUE_CHARS else f"{k}=({len(str(v))} chars)"
            for k, v in data.items()
        )
        lines += textwrap.wrap(
            f"metadata {name}: {shown}", 100, initial_indent="  ", subsequent_indent="      "
        )
    lines.append("")
    lines.append(
        f"{'topic':32} {'count':>9} {'rate Hz':>9} {'first t':>9} {'last t':>9} "
        f"{'max gap':>8} {'gaps':>5}"
    )
    for ts in s.topics:
        lines.append(
            f"{ts.key:32} {ts.count:9d} {_num(ts.rate_hz, 2):>9} {_num(ts.first_t, 2):>9} "
            f"{_num(ts.last_t, 2):>9} {_num(ts.max_gap_s, 3):>8} {ts.gaps:5d}"
            + ("" if ts.sim_time else "  (no t: receive time)")
        )
    for table in s.errors:
        lines.append("")
        lines.append(f"{table.name} (armed samples; m, psi in rad; settle: s from arming)")
        lines.append(
            f"  {'axis':5} {'samples':>8} {'RMS':>9} {'max':>9} {'IAE':>10} "
            f"{'settle s':>9} {'RMS settled':>12}"
        )
        for a in table.axes:
            lines.append(
                f"  {a.axis:5} {a.samples:8d} {_num(a.rms, 4):>9} {_num(a.max, 4):>9} "
                f"{_num(a.iae, 3):>10} {_num(a.settling_s, 2):>9} {_num(a.settled_rms, 4):>12}"
            )
    if s.effort is not None:
        e = s.effort
        lines.append("")
        lines.append("control effort (X, Y, Z in N, N in N m)")
        lines.append(
            "  force RMS " + "  ".join(f"{k}={_num(v, 1)}" for k, v in e.force_rms.items())
        )
        lines.append(
            "  force max " + "  ".join(f"{k}={_num(v, 1)}" for k, v in e.force_max.items())
        )
        lines.append(
            f"  thrusters: mean |u| {_num(e.thrust_mean_abs)}, max |u| {_num(e.thrust_max_abs)}"
        )
        lines.append(f"  saturated {_num(e.saturated_s, 2)} s ({100 * e.saturated_fraction:.1f} %)")
    if s.timing is not None:
        lines.append(
            f"control loop: period p50 {_num(s.timing.p50_ms)} ms, worst p99 "
            f"{_num(s.timing.p99_max_ms)} ms, {s.timing.overruns} overruns"
        )
    if s.events:
        lines.append("")
        lines.append(f"events ({len(s.events)})")
        shown = s.events if len(s.events) <= max_events else s.events[:max_events]
        lines += [f"  {_num(ev.t, 2):>9} s  {ev.text}" for ev in shown]
        if len(s.events) > max_events:
            lines.append(f"  ... {len(s.events) - max_events} more")
    return "\n".join(lines)
