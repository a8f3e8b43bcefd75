"""Navigation results: the paper's spiral and a survey flown on the estimator (issue 20).

Both missions fly in one process (``run_closed_loop(nav="sensors")``) with the bundled vehicle's
sensors (IMU, compass calibrated on deck, depth, DVL, GPS at the surface, USBL), for LADRC and
for the PID baseline built as tools/paper_results.py builds both:

- spiral: eq. (36) from rest at its start point, over a site whose bottom is 30 m under the
  spiral's end (the DVL has bottom lock in its last 20 m only; above that the USBL, whose
  noise grows with the range, bounds the position);
- survey: the lawnmower at 30 m depth of campaign/survey.py over a 60 m deep site (the DVL
  30 m above the bottom), dived to from the surface at the origin.

The tracking error splits into the control error (reference minus the estimate flown on) and
the navigation error (the estimate minus truth), per axis; RMS and max over the samples after
SETTLE_S (the estimator's start transient and the dive's first seconds), their count given.
Prints the table; with ``--docs DIR`` writes DIR/navigation-results.md and its figures under
DIR/figures/ (trajectories truth / estimate / reference, the error split over time).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from autopilot.core.controller import make_controller  # noqa: E402
from autopilot.core.guidance.executor import Guidance  # noqa: E402
from autopilot.core.mission.limits import MissionLimits  # noqa: E402
from autopilot.core.trajectory import PaperSpiral  # noqa: E402
from auvlink.vehicle import VehicleParams, load_vehicle  # noqa: E402
from campaign.survey import (  # noqa: E402
    LEG_M,
    LEGS,
    SPACING_M,
    START_POSE,
    SURVEY_DEPTH_M,
    SURVEY_SPEED,
    lawnmower,
)
from sitl.closed_loop import RunLog, run_closed_loop  # noqa: E402
from sitl.dynamics import VehicleState  # noqa: E402
from tools.paper_results import markdown  # noqa: E402

AXES = ("x", "y", "z", "psi")
CONTROLLERS = ("ladrc", "pid")
MISSIONS = ("spiral", "survey")
SETTLE_S = 30.0
SURVEY_SITE_M = 60.0
SPIRAL_BOTTOM_BELOW_END_M = 30.0
FIGURE_DPI = 72
MAX_POINTS = 3000
"""Samples drawn per line at most: the figures stay small PNGs."""
DEFAULT_DURATION = {"spiral": 300.0, "survey": 400.0}
PAGE = "navigation-results.md"
FIGURES = "figures"


def with_seafloor(vehicle: VehicleParams, depth: float) -> VehicleParams:
    """The vehicle with the DVL's seafloor at ``depth`` m."""
    sensors = dataclasses.replace(vehicle.sensors, seafloor_depth=depth)
    return dataclasses.replace(vehicle, sensors=sensors)


def fly(mission: str, kind: str, duration: float, seed: int, progress=None) -> RunLog:
    """One mission with one controller on the estimator."""
    vehicle = load_vehicle("auv")
    if mission == "spiral":
        spiral = PaperSpiral()
        p = spiral.sample(0.0).pos
        bottom = spiral.descent_rate * duration + SPIRAL_BOTTOM_BELOW_END_M
        plant = with_seafloor(vehicle, bottom)
        start = VehicleState(0.0, p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0, 0.0)
        reference = spiral
    else:
        plant = with_seafloor(vehicle, SURVEY_SITE_M)
        start = VehicleState(0.0, *START_POSE, 0.0, 0.0, 0.0, 0.0)
        reference = Guidance(lawnmower(), START_POSE, MissionLimits.for_vehicle(plant))
    controller = make_controller(plant, kind)
    log = run_closed_loop(
        plant, controller, reference, duration, start, seed=seed, progress=progress,
        nav="sensors",
    )  # fmt: skip
    if isinstance(reference, Guidance):
        log.meta["completed"] = reference.finished
    return log


def split_rows(mission: str, kind: str, log: RunLog) -> list[list[str]]:
    """Per axis: RMS and max of the control and the navigation errors after SETTLE_S."""
    settled = log.t >= SETTLE_S
    n = int(np.count_nonzero(settled))
    control, navigation = log.control_error()[settled], log.navigation_error()[settled]
    rows = []
    for i, axis in enumerate(AXES):
        unit = 1e3  # mm and mrad
        c, e = control[:, i], navigation[:, i]
        rows.append(
            [
                mission,
                kind,
                axis,
                f"{unit * _rms(c):.1f}",
                f"{unit * np.abs(c).max():.1f}",
                f"{unit * _rms(e):.1f}",
                f"{unit * np.abs(e).max():.1f}",
                str(n),
            ]
        )
    return rows


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e * e))) if len(e) else math.nan


HEADER = [
    "mission",
    "ctrl",
    "axis",
    "control RMS",
    "control max",
    "navigation RMS",
    "navigation max",
    "samples",
]


def thinned(log: RunLog) -> RunLog:
    """Every k-th sample of the columns plotted, at most MAX_POINTS of them."""
    k = max(1, len(log.t) // MAX_POINTS)
    columns = ("t", "truth", "reference", "fix")
    return dataclasses.replace(log, **{c: getattr(log, c)[::k] for c in columns})


def plot_trajectory(mission: str, logs: dict[str, RunLog], path: Path) -> None:
    """Truth, estimate flown on and reference, top view and depth over time (LADRC's run, and
    PID's truth)."""
    fig, (top, depth) = plt.subplots(1, 2, figsize=(8, 3.6))
    logs = {kind: thinned(log) for kind, log in logs.items()}
    log = logs["ladrc"]
    top.plot(log.reference[:, 1], log.reference[:, 0], "k--", lw=1, label="reference")
    top.plot(log.fix[:, 1], log.fix[:, 0], color="tab:orange", lw=0.8, label="estimate (LADRC)")
    top.plot(log.truth[:, 1], log.truth[:, 0], color="tab:blue", lw=0.8, label="truth (LADRC)")
    if "pid" in logs:
        pid = logs["pid"]
        top.plot(pid.truth[:, 1], pid.truth[:, 0], color="tab:red", lw=0.6, label="truth (PID)")
    top.set_xlabel("y east [m]")
    top.set_ylabel("x north [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.legend(fontsize=7)
    depth.plot(log.t, log.reference[:, 2], "k--", lw=1)
    depth.plot(log.t, log.fix[:, 2], color="tab:orange", lw=0.8)
    depth.plot(log.t, log.truth[:, 2], color="tab:blue", lw=0.8)
    depth.invert_yaxis()
    depth.set_xlabel("t [s]")
    depth.set_ylabel("z depth [m]")
    fig.suptitle(f"{mission}: trajectories", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def plot_split(mission: str, logs: dict[str, RunLog], path: Path) -> None:
    """Control error and navigation error over time, per axis, for each controller."""
    fig, axes = plt.subplots(4, 1, figsize=(8, 6.4), sharex=True)
    logs = {kind: thinned(log) for kind, log in logs.items()}
    colours = {"ladrc": "tab:blue", "pid": "tab:red"}
    for kind, log in logs.items():
        control, navigation = log.control_error(), log.navigation_error()
        for i, ax in enumerate(axes):
            ax.plot(log.t, control[:, i], color=colours[kind], lw=0.6, label=f"control ({kind})")
            if kind == "ladrc":
                ax.plot(log.t, navigation[:, i], color="tab:orange", lw=0.6, label="navigation")
    settled = {kind: log.t >= SETTLE_S for kind, log in logs.items()}
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"{AXES[i]} [{'rad' if i == 3 else 'm'}]")
        ax.axvline(SETTLE_S, color="grey", lw=0.5, ls=":")
        peak = max(
            max(np.abs(log.control_error()[settled[k], i]).max(initial=0.0),
                np.abs(log.navigation_error()[settled[k], i]).max(initial=0.0))
            for k, log in logs.items()
        )  # fmt: skip
        if peak > 0.0:  # the settled part fills the axes; the start's transient is clipped
            ax.set_ylim(-1.3 * peak, 1.3 * peak)
    axes[0].legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{mission}: control error (reference - estimate), navigation error", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)


def horizontal_drift(logs: dict[str, RunLog]) -> float:
    """The largest horizontal navigation error (m) after SETTLE_S over the runs given."""
    return max(
        float(np.hypot(*log.navigation_error()[log.t >= SETTLE_S, :2].T).max(initial=0.0))
        for log in logs.values()
    )


def smaller_control_error(logs: dict[str, RunLog]) -> str:
    """The controller whose horizontal control error after SETTLE_S has the smaller RMS."""

    def rms(log: RunLog) -> float:
        return _rms(log.control_error()[log.t >= SETTLE_S, :2].ravel())

    return min(logs, key=lambda kind: rms(logs[kind]))


def page(
    table: str, durations: dict[str, float], seed: int, counts: list[str],
    drift: dict[str, float], smaller: dict[str, str],
) -> str:  # fmt: skip
    """The docs page: what was flown, the table, the figures."""
    better = " ".join(
        f"On the {m}, {smaller[m].upper()}'s horizontal control error is the smaller (RMS of x "
        "and y)."
        for m in MISSIONS
    )
    figures = "\n".join(
        f"![{m}: trajectories]({FIGURES}/nav-{m}-trajectory.png)\n"
        f"![{m}: error split]({FIGURES}/nav-{m}-errors.png)\n"
        for m in MISSIONS
    )
    return f"""# Navigation results: the spiral and a survey on the estimator

Regenerated by `python -m tools.nav_results --docs docs` (`tools/nav_results.py`): the
in-process closed loop with the bundled vehicle's navigation sensors and the autopilot's
estimator in the loop ([navigation.md](navigation.md)), seed {seed}, for LADRC and the PID
baseline. The spiral (eq. 36, {durations["spiral"]:g} s) flies over a site whose bottom lies
{SPIRAL_BOTTOM_BELOW_END_M:g} m under its end, so the DVL has bottom lock only in its last
20 m and the USBL, whose noise grows with the slant range (0.5 m + 1 % of it per axis), bounds
the position; the survey ({durations["survey"]:g} s) is a lawnmower at {SURVEY_DEPTH_M:g} m
depth over a {SURVEY_SITE_M:g} m deep site: {LEGS} legs of {LEG_M:g} m, {SPACING_M:g} m apart,
at {SURVEY_SPEED:g} m/s, dived to from the surface (GPS there, then the USBL and the DVL).

The tracking error (reference minus truth) splits into the **control error** (reference minus
the estimate the controller flew on) and the **navigation error** (the estimate minus truth).
RMS and max over the samples after {SETTLE_S:g} s (the estimator's start and the first
seconds of the dive), at 100 Hz; x, y, z in mm, psi in mrad.

{table}

On the survey the horizontal navigation error (the distance between the estimate and the
truth) stays under {drift["survey"]:.2f} m after {SETTLE_S:g} s: the DVL's velocity keeps the
dead reckoning tight and the USBL's fixes, 0.8-1.2 m SD over its ranges, bound its drift. On the
spiral it reaches {drift["spiral"]:.2f} m: without bottom lock the position rests on the USBL,
whose fixes are 0.5 + 0.01 x range m per axis (3.5 m at 300 m), and the estimate wanders
about one fix SD. When the DVL finds the bottom near the end, the estimate moves onto the
truth within seconds, and the controllers fly that move as a step (the spike in the control
error and the heading there): the navigation error becomes control error, as it would on a
vehicle. {better}

What the estimator did with each sensor's readings (fused / gated / refused):

{chr(10).join(f"- {c}" for c in counts)}

{figures}"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spiral-duration", type=float, default=DEFAULT_DURATION["spiral"])
    ap.add_argument("--survey-duration", type=float, default=DEFAULT_DURATION["survey"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--docs", type=Path, help="write navigation-results.md and figures here")
    args = ap.parse_args()
    durations = {"spiral": args.spiral_duration, "survey": args.survey_duration}
    for mission, duration in durations.items():
        if not duration > SETTLE_S:
            ap.error(f"--{mission}-duration must be above {SETTLE_S:g} s, got {duration:g}")
    rows: list[list[str]] = []
    counts: list[str] = []
    logs: dict[str, dict[str, RunLog]] = {m: {} for m in MISSIONS}
    total = sum(durations[m] for m in MISSIONS) * len(CONTROLLERS)
    with tqdm(total=total, desc="navigation results", unit="sim s") as bar:
        for mission in MISSIONS:
            for kind in CONTROLLERS:
                done = bar.n

                def progress(t: float, done: float = done) -> None:
                    bar.update(done + t - bar.n)

                log = fly(mission, kind, durations[mission], args.seed, progress)
                bar.update(done + durations[mission] - bar.n)
                logs[mission][kind] = log
                rows += split_rows(mission, kind, log)
                completed = {True: ", mission completed", False: ", mission NOT completed"}
                done_text = completed.get(log.meta.get("completed"), "")
                counts.append(f"{mission}, {kind}{done_text}: {log.meta['nav_counts']}")
    table = markdown(rows, HEADER)
    print(table)
    print()
    print("\n".join(counts))
    if args.docs:
        figures = args.docs / FIGURES
        figures.mkdir(parents=True, exist_ok=True)
        for mission in MISSIONS:
            plot_trajectory(mission, logs[mission], figures / f"nav-{mission}-trajectory.png")
            plot_split(mission, logs[mission], figures / f"nav-{mission}-errors.png")
        drift = {mission: horizontal_drift(logs[mission]) for mission in MISSIONS}
        smaller = {mission: smaller_control_error(logs[mission]) for mission in MISSIONS}
        text = page(table, durations, args.seed, counts, drift, smaller)
        (args.docs / PAGE).write_text(text)
        print(f"wrote {args.docs / PAGE} and its figures under {figures}")


if __name__ == "__main__":
    main()
