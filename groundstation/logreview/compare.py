"""Two recordings side by side: the headline figures of both summaries, and overlaid plots."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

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
            rows.append(Row(f"{ta.name} {xa.axis} RMS", xa.rms, xb.rms))
            rows.append(Row(f"{ta.name} {xa.axis} max", xa.max, xb.max))
            rows.append(Row(f"{ta.name} {xa.axis} IAE", xa.iae, xb.iae))
            rows.append(Row(f"{ta.name} {xa.axis} settling [s]", xa.settling_s, xb.settling_s))
    if a.effort is not None and b.effort is not None:
        for name in a.effort.force_rms:
            rows.append(
                Row(
                    f"force {name} RMS",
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
    lines = [f"A: {a.path}", f"B: {b.path}", ""]
    lines.append(f"{'':{width}} {'A':>11} {'B':>11} {'B - A':>11}")
    for r in compare_rows(a, b):
        lines.append(f"{r.name:{width}} {_fmt(r.a):>11} {_fmt(r.b):>11} {_fmt(r.change):>11}")
    for label, s in (("A", a), ("B", b)):
        lines += [f"{label} problem: {p}" for p in s.problems]
    return "\n".join(lines)


def compare_logs(
    a: LogData, b: LogData, out_dir: str | Path | None = None
) -> tuple[str, list[Path]]:
    """The comparison text, and overlaid figures in ``out_dir`` if given."""
    text = format_comparison(summarize_log(a), summarize_log(b))
    files = plot_runs([Run("A", a), Run("B", b)], out_dir) if out_dir is not None else []
    return text, files
