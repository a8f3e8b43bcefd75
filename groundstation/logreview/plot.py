"""The paper's figures from a recording, as PNG files (matplotlib, Agg: no display needed).

path.png (3-D path with its XY and XZ projections), positions.png and velocities.png
(desired, estimated, actual), errors.png (tracking and estimation errors), disturbance.png
(the observers' total-disturbance estimates), forces.png and thrusters.png (generalised forces,
thruster commands, saturation). Time plots shade the flight modes. Several runs can be
overlaid (``log compare``): the first run's setpoint is drawn once, each run's own lines in
its colour.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402

from groundstation.logreview.reader import LogData, Series  # noqa: E402
from groundstation.logreview.summary import AXES, FORCES, match_by_time, wrap  # noqa: E402

MAX_POINTS = 20_000
AXIS_LABELS = {"x": "x north [m]", "y": "y east [m]", "z": "z depth [m]", "psi": "psi [rad]"}
RATE_LABELS = {"x": "vx [m/s]", "y": "vy [m/s]", "z": "vz [m/s]", "psi": "r [rad/s]"}
DISTURBANCE_LABELS = {
    "x": "x [m/s^2]",
    "y": "y [m/s^2]",
    "z": "z [m/s^2]",
    "psi": "psi [rad/s^2]",
}
VELOCITY_FIELDS = {"x": "vx", "y": "vy", "z": "vz", "psi": "r"}
MODE_COLOURS = ("#e8e8e8", "#dcebf7", "#e6f4e1", "#fbeadb", "#efe3f3", "#f7f3d9")
RUN_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple")


@dataclass(frozen=True)
class Run:
    """A labelled log to draw."""

    label: str
    log: LogData


def _thin(t: np.ndarray, *ys: np.ndarray) -> tuple[np.ndarray, ...]:
    step = max(1, int(np.ceil(t.size / MAX_POINTS)))
    return (t[::step], *(y[::step] for y in ys))


def truth_velocity(truth: Series) -> dict[str, np.ndarray]:
    """Earth-frame velocities of the truth (body u, v rotated by psi; w and r as they are)."""
    psi, u, v = truth.col("psi"), truth.col("u"), truth.col("v")
    c, s = np.cos(psi), np.sin(psi)
    return {"x": u * c - v * s, "y": u * s + v * c, "z": truth.col("w"), "psi": truth.col("r")}


def mode_spans(status: Series | None) -> list[tuple[float, float, str]]:
    """(start, end, mode) of each stretch of one mode."""
    if status is None or "mode" not in status.columns or not len(status):
        return []
    mode, t = status.columns["mode"], status.t
    cuts = [0, *(np.flatnonzero(mode[1:] != mode[:-1]) + 1).tolist(), len(t)]
    return [
        (float(t[a]), float(t[min(b, len(t) - 1)]), str(mode[a]))
        for a, b in itertools.pairwise(cuts)
    ]


def _shade(axes: Sequence[plt.Axes], status: Series | None) -> None:
    spans = mode_spans(status)
    colours: dict[str, str] = {}
    for start, end, mode in spans:
        colour = colours.setdefault(mode, MODE_COLOURS[len(colours) % len(MODE_COLOURS)])
        for ax in axes:
            ax.axvspan(start, end, color=colour, alpha=0.6, lw=0, zorder=0)
    if colours:
        handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours.values()]
        axes[0].figure.legend(  # a row under the title, clear of the panels' own legends
            handles,
            list(colours),
            loc="upper center",
            bbox_to_anchor=(0.5, 0.97),
            ncol=len(colours),
            title="mode (shaded)",
            fontsize=7,
            title_fontsize=7,
            frameon=False,
        )


def _time_figure(rows: int, title: str) -> tuple[plt.Figure, list[plt.Axes]]:
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(10, 2.2 * rows + 0.8), squeeze=False)
    fig.suptitle(title)
    axes = list(axes[:, 0])
    axes[-1].set_xlabel("simulation time t [s]")
    return fig, axes


def _save(fig: plt.Figure, path: Path, out: list[Path], tight: bool = True) -> None:
    for ax in fig.axes:
        if ax.get_legend() is None and ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
        ax.grid(True, alpha=0.3)
    if tight:
        fig.tight_layout(rect=(0, 0, 1, 0.93) if fig.legends else (0, 0, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    out.append(path)


def _plot(ax: plt.Axes, s: Series | None, y: np.ndarray, **kw) -> None:
    if s is None or not len(s):
        return
    t, yy = _thin(s.t, y)
    ax.plot(t, yy, lw=1.0, **kw)


def _prefix(run: Run, many: bool) -> str:
    return f"{run.label} " if many else ""


def _path_figure(runs: Sequence[Run], out_dir: Path, out: list[Path]) -> None:
    fig = plt.figure(figsize=(15, 5))
    grid = fig.add_gridspec(
        1, 3, width_ratios=(1.25, 1, 1), wspace=0.3, left=0.02, right=0.98, bottom=0.1, top=0.9
    )
    ax3 = fig.add_subplot(grid[0], projection="3d")
    axy, axz = fig.add_subplot(grid[1]), fig.add_subplot(grid[2])
    ax3.set_box_aspect(None, zoom=0.82)  # room for the depth label, clear of the plan view
    many = len(runs) > 1
    for k, run in enumerate(runs):
        colour = RUN_COLOURS[k % len(RUN_COLOURS)]
        lines = [("control/setpoint", "desired", "--", "k")] if k == 0 else []
        lines += [("nav/estimate", "estimated", ":", colour), ("sim/truth", "actual", "-", colour)]
        for topic, name, style, c in lines:
            s = run.log.topic(topic)
            if s is None or not len(s):
                continue
            _, x, y, z = _thin(s.t, s.col("x"), s.col("y"), s.col("z"))
            label = name if topic == "control/setpoint" else _prefix(run, many) + name
            ax3.plot(x, y, z, style, color=c, lw=1, label=label)
            axy.plot(y, x, style, color=c, lw=1, label=label)
            axz.plot(x, z, style, color=c, lw=1, label=label)
    ax3.set(xlabel="x north [m]", ylabel="y east [m]", zlabel="z depth [m]", title="3-D path")
    ax3.invert_zaxis()
    axy.set(xlabel="y east [m]", ylabel="x north [m]", title="XY (plan view)")
    axy.set_aspect("equal", adjustable="datalim")
    axz.set(xlabel="x north [m]", ylabel="z depth [m]", title="XZ")
    axz.invert_yaxis()
    _save(fig, out_dir / "path.png", out, tight=False)  # tight_layout cannot place 3-D axes


def _axes_figure(
    runs: Sequence[Run], title: str, labels: dict[str, str], lines, path: Path, out: list[Path]
) -> None:
    """Four rows (x, y, z, psi); ``lines(run, k, axis)`` yields (series, values, style)."""
    fig, axes = _time_figure(4, title)
    for k, run in enumerate(runs):
        for ax, axis in zip(axes, AXES, strict=True):
            for s, values, style in lines(run, k, axis):
                _plot(ax, s, values, **style)
    for ax, axis in zip(axes, AXES, strict=True):
        ax.set_ylabel(labels[axis])
    _shade(axes, runs[0].log.topic("status"))
    _save(fig, path, out)


def _state_lines(kind: str, many: bool):
    def lines(run: Run, k: int, axis: str):
        log, colour = run.log, RUN_COLOURS[k % len(RUN_COLOURS)]
        pre = _prefix(run, many)
        sp, est, truth = (log.topic(t) for t in ("control/setpoint", "nav/estimate", "sim/truth"))
        if kind == "position":
            field = axis
            actual = truth.col(axis) if truth is not None else None
        else:
            field = VELOCITY_FIELDS[axis]
            actual = truth_velocity(truth)[axis] if truth is not None else None
        if k == 0 and sp is not None:
            yield sp, sp.col(field), {"color": "k", "ls": "--", "label": "desired"}
        if est is not None:
            yield est, est.col(field), {"color": colour, "ls": ":", "label": pre + "estimated"}
        if truth is not None:
            yield truth, actual, {"color": colour, "label": pre + "actual"}

    return lines


def _error_lines(many: bool):
    def lines(run: Run, k: int, axis: str):
        log, colour = run.log, RUN_COLOURS[k % len(RUN_COLOURS)]
        pre = _prefix(run, many)
        pairs = (
            ("control/setpoint", "sim/truth", "tracking", "-"),
            ("nav/estimate", "sim/truth", "estimation", ":"),
        )
        for ref_topic, meas_topic, name, ls in pairs:
            ref, meas = log.topic(ref_topic), log.topic(meas_topic)
            if ref is None or meas is None:
                continue
            ia, ib = match_by_time(ref.t, meas.t)
            e = ref.col(axis)[ia] - meas.col(axis)[ib]
            if axis == "psi":
                e = wrap(e)
            matched = Series(ref.key, ref.t[ia], ref.log_time[ia], {})
            yield matched, e, {"color": colour, "ls": ls, "label": f"{pre}{name} error"}

    return lines


def _topic_lines(topic: str, many: bool):
    def lines(run: Run, k: int, axis: str):
        s = run.log.topic(topic)
        if s is not None:
            style = {
                "color": RUN_COLOURS[k % len(RUN_COLOURS)],
                "label": run.label if many else None,
            }
            yield s, s.col(axis), style

    return lines


def _forces_figure(runs: Sequence[Run], path: Path, out: list[Path]) -> None:
    fig, axes = _time_figure(4, "generalised forces (body frame)")
    many = len(runs) > 1
    for k, run in enumerate(runs):
        s = run.log.topic("control/command")
        for ax, name in zip(axes, FORCES, strict=True):
            label = run.label if many else None
            _plot(
                ax,
                s,
                s.col(name) if s is not None else None,
                color=RUN_COLOURS[k % len(RUN_COLOURS)],
                label=label,
            )
            ax.set_ylabel(f"{name} [{'N m' if name == 'N' else 'N'}]")
    _shade(axes, runs[0].log.topic("status"))
    _save(fig, path, out)


def _thrusters_figure(run: Run, path: Path, out: list[Path]) -> None:
    s = run.log.topic("control/command")
    if s is None or "thrust" not in s.columns:
        return
    fig, axes = _time_figure(1, "thruster commands (shaded: saturated)")
    ax = axes[0]
    thrust = s.columns["thrust"]
    for j in range(thrust.shape[1]):
        _plot(ax, s, thrust[:, j], label=f"thruster {j + 1}")
    sat = s.col("saturated") > 0.5
    edges = np.flatnonzero(np.diff(np.concatenate([[0], sat.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(s.t[a], s.t[min(b, len(s) - 1)], color="tab:red", alpha=0.15, lw=0)
    ax.set_ylabel("command [-1..1]")
    ax.set_ylim(-1.1, 1.1)
    ax.set_xlim(float(s.t[0]), float(s.t[-1]))  # the whole run, as the other figures: the
    # commands start at arming
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    _save(fig, path, out)


def plot_runs(runs: Sequence[Run], out_dir: str | Path) -> list[Path]:
    """Draw the figures of one run (or several overlaid) into ``out_dir``; returns the files."""
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    many = len(runs) > 1
    out: list[Path] = []
    _path_figure(runs, directory, out)
    _axes_figure(
        runs,
        "positions",
        AXIS_LABELS,
        _state_lines("position", many),
        directory / "positions.png",
        out,
    )
    _axes_figure(
        runs,
        "velocities (earth frame)",
        RATE_LABELS,
        _state_lines("velocity", many),
        directory / "velocities.png",
        out,
    )
    _axes_figure(
        runs,
        "errors (tracking: setpoint - truth; estimation: estimate - truth)",
        AXIS_LABELS,
        _error_lines(many),
        directory / "errors.png",
        out,
    )
    if any(r.log.topic("control/disturbance") is not None for r in runs):
        _axes_figure(
            runs,
            "total-disturbance estimates",
            DISTURBANCE_LABELS,
            _topic_lines("control/disturbance", many),
            directory / "disturbance.png",
            out,
        )
    if any(r.log.topic("control/command") is not None for r in runs):
        _forces_figure(runs, directory / "forces.png", out)
        if not many:
            _thrusters_figure(runs[0], directory / "thrusters.png", out)
    return out


def plot_log(log: LogData, out_dir: str | Path) -> list[Path]:
    """The figures of one recording."""
    return plot_runs([Run(log.path.stem, log)], out_dir)
