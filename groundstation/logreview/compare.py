"""Two recordings side by side: the headline figures of both summaries, and overlaid plots."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from groundstation.logreview.plot import Run, plot_runs
from groundstation.logreview.reader import LogData
from groundstation.logreview.summary import LogSummary, summarize_log


@dataclass(frozen=True)
class Row:
    """One compared figure: its name and the value in each run."""

    name: str
    a: float
    b: float

    @property
    def change(self) -> float:
        """b - a."""
        return self.b - self.a


def compare_rows(a: LogSummary, b: LogSummary) -> list[Row]:
    """The figures both summaries have, in a fixed order."""
    rows = [
        Row("duration [s]", a.duration_s, b.duration_s),
        Row("messages", a.messages, b.messages),
    ]
    tables_b = {t.name: t for t in b.errors}
    for ta in a.errors:
        tb = tables_b.get(ta.name)
        if tb is None:
            continue
        for xa, xb in zip(ta.axes, tb.axes, strict=True):
            unit = "rad" if xa.axis == "psi" else "m"
            rows.append(Row(f"{ta.name} {xa.axis} RMS [{unit}]", xa.rms, xb.rms))
            rows.append(Row(f"{ta.name} {xa.axis} max [{unit}]", xa.max, xb.max))
            rows.append(Row(f"{ta.name} {xa.axis} IAE [{unit} s]", xa.iae, xb.iae))
            rows.append(Row(f"{ta.name} {xa.axis} settling [s]", xa.settling_s, xb.settling_s))
    if a.effort is not None and b.effort is not None:
        for name in a.effort.force_rms:
            rows.append(
                Row(
                    f"force {name} RMS [{'N m' if name == 'N' else 'N'}]",
                    a.effort.force_rms[name],
                    b.effort.force_rms.get(name, math.nan),
                )
            )
        rows.append(Row("thrust mean |u|", a.effort.thrust_mean_abs, b.effort.thrust_mean_abs))
        rows.append(Row("saturated [s]", a.effort.saturated_s, b.effort.saturated_s))
    return rows


def _fmt(x: float) -> str:
    if not math.isfinite(x):
        return "-"
    return f"{x:.0f}" if abs(x) >= 1000 or float(x).is_integer() else f"{x:.4g}"


def format_comparison(a: LogSummary, b: LogSummary) -> str:
    """A table: figure, A, B, B - A."""
    width = 52
    lines = [
        f"{label}: {s.path}" + (f" (controller {c})" if (c := _controller(s.metadata)) else "")
        for label, s in (("A", a), ("B", b))
    ]
    lines.append("")
    lines.append(f"{'':{width}} {'A':>11} {'B':>11} {'B - A':>11}")
    for r in compare_rows(a, b):
        lines.append(f"{r.name:{width}} {_fmt(r.a):>11} {_fmt(r.b):>11} {_fmt(r.change):>11}")
    for label, s in (("A", a), ("B", b)):
        lines += [f"{label} problem: {p}" for p in s.problems]
    return "\n".join(lines)


def _controller(metadata: dict[str, dict[str, str]]) -> str:
    """The controller the autopilot said it ran ("" if the log does not say)."""
    return metadata.get("autopilot", {}).get("controller", "")


def run_label(label: str, log: LogData) -> str:
    """``A: name (ladrc)``: which file and controller a curve is, in a plot's legend."""
    controller = _controller(log.metadata)
    return f"{label}: {log.path.stem}" + (f" ({controller})" if controller else "")


def _arming_time(log: LogData) -> float:
    """Simulation time of the first armed status, NaN if the log never says."""
    status = log.topic("status")
    if status is None:
        return math.nan
    armed = np.flatnonzero(status.col("armed") > 0.5)
    return float(status.t[armed[0]]) if armed.size else math.nan


def align_at_arming(reference: LogData, other: LogData) -> tuple[LogData, float]:
    """``other`` with its times moved so that it arms when ``reference`` does, and by how much
    (0 when either never says): runs are armed after different idle times, and scenarios
    count from arming, so overlays line up there."""
    shift = _arming_time(reference) - _arming_time(other)
    if not math.isfinite(shift) or shift == 0.0:
        return other, 0.0
    series = {key: replace(s, t=s.t + shift) for key, s in other.series.items()}
    return replace(other, series=series), shift


def compare_logs(
    a: LogData, b: LogData, out_dir: str | Path | None = None
) -> tuple[str, list[Path]]:
    """The comparison text, and overlaid figures in ``out_dir`` if given."""
    text = format_comparison(summarize_log(a), summarize_log(b))
    label_b = run_label("B", b)
    b, shift = align_at_arming(a, b)
    if shift:
        label_b += f", shifted {shift:+.1f} s to arm with A"
    runs = [Run(run_label("A", a), a), Run(label_b, b)]
    files = plot_runs(runs, out_dir) if out_dir is not None else []
    return text, files
