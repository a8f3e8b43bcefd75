"""``campaign run --stack N``: the N worst runs flown again by the real processes, recorded.

In process, a run is the controller and guidance alone; the re-flight is the whole vehicle:
`sitl --lockstep --scenario` with the draw's scenario file and seed, `autopilot --controller`
with the run's gains set as parameters, `groundstation spiral --run` flying the paper's spiral
as a mission, and `groundstation record` on the bus from before the first process to after the
last, so the MCAP holds everything they published. The two need not agree to the bit (the
processes start the mission a moment after arming, over a real link), but a run that was bad
in process and is fine on the stack is worth knowing about.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

from auvlink.processes import fly_spiral, groundstation
from campaign.outputs import CampaignDir
from campaign.runs import gains_for, spiral_depth
from campaign.spec import CampaignSpec

WALL_MARGIN_S = 120.0
"""A re-flight still going after this plus its simulated seconds of wall time is stopped."""
PARAM_RANGE = {"WC": (0.05, 50.0), "W0": (0.1, 500.0), "B0": (1e-6, 10.0)}
"""What the autopilot's ADRC_* parameters accept (autopilot/mavlink/param_service.py)."""


def worst_runs(folder: CampaignDir, n: int, by: str) -> list[dict]:
    """The ``n`` flown runs with the largest ``by``, worst first (ties by run id)."""
    flown = [
        r
        for r in folder.results().values()
        if r.get("status") == "ok" and (r.get("metrics") or {}).get(by) is not None
    ]
    flown.sort(key=lambda r: (-float(r["metrics"][by]), r["run"]))
    return flown[:n]


def autopilot_params(spec: CampaignSpec, gains: list) -> dict[str, float]:
    """The ADRC_* parameters that give the autopilot a run's gains (only those that differ
    from its defaults); ValueError for a value the parameters cannot hold."""
    values = tuple((a, k, float(v)) for a, k, v in gains)
    nominal = gains_for(spec.vehicle, ())
    wanted = gains_for(spec.vehicle, values)
    params: dict[str, float] = {}
    for axis, g in wanted.items():
        for key, value, default in (
            ("WC", g.wc, nominal[axis].wc),
            ("W0", g.w0, nominal[axis].w0),
            ("B0", g.b0, nominal[axis].b0),
        ):
            if math.isclose(value, default, rel_tol=1e-12):
                continue
            low, high = PARAM_RANGE[key]
            name = f"ADRC_{axis.upper()}_{key}"
            if not low <= value <= high:
                raise ValueError(
                    f"{name} = {value:g} is outside what it accepts ({low:g}-{high:g})"
                )
            params[name] = value
    return params


def refly_worst(spec: CampaignSpec, folder: CampaignDir, n: int, by: str) -> Iterator[str]:
    """Re-fly the worst runs one after the other; a line of news per run."""
    runs = worst_runs(folder, n, by)
    if not runs:
        yield "--stack: no flown run to re-fly"
        return
    if spec.mission != "spiral":
        yield f"--stack: the processes fly the spiral mission, not {spec.mission}"
    depth = spiral_depth(spec.duration)
    for r in runs:
        run = r["run"]
        try:
            params = autopilot_params(spec, r.get("gains") or [])
        except ValueError as exc:
            yield f"--stack {run}: not re-flown: {exc}"
            continue
        where = folder.stack / run
        scenario = (folder.path / r["scenario"]).resolve()
        flight = fly_spiral(
            where,
            r["controller"],
            depth,
            ("--scenario", str(scenario), "--seed", str(r["seed"])),
            whole_run=True,
            output=where / "groundstation.log",
            timeout=WALL_MARGIN_S + depth,
            params=params,
        )
        summary = groundstation("log", "summary", str(flight.log), capture_output=True)
        (where / "summary.txt").write_text(summary.stdout + summary.stderr)
        state = "completed" if flight.completed else "NOT completed: " + "; ".join(flight.problems)
        yield (
            f"--stack {run} ({by} {r['metrics'][by]:.4g} in process): {state} in "
            f"{flight.wall_s:.0f} s, log {_relative(flight.log)}"
        )


def _relative(path: Path) -> str:
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)
