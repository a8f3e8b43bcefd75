"""The figures of one run, computed where it was flown: a worker returns a few hundred bytes,
not the run's columns.

Errors are reference minus truth at every control tick (``RunLog.tracking_error``), counted over
the whole run; it splits into the control error (reference minus the fix flown on) and the
navigation error (the fix minus truth), whose RMS and max are given too (the navigation
error is the measurement noise with the ideal pose, the estimator's error with the sensors).
Bands are the paper table's (``auvlink.metrics``): 5 cm per axis, 0.01 rad for yaw, 5 cm for
the 3-D path error. A time that never happens (never settled, never recovered, never detected)
is None, as is a time that does not apply (no event to recover from).
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

from auvlink.metrics import PATH_BAND_M, SETTLING_BAND, settling_time
from sitl.closed_loop import RunLog
from sitl.events import ThrusterFault, disturbing_event
from sitl.scenario import Scenario

AXES = ("x", "y", "z", "psi")
FAILED_EFFICIENCY = 0.35
"""A thruster fault at or below this efficiency is one the monitor is meant to convict (it
convicts a lost fraction of 0.65 or more)."""

METRIC_NAMES = (
    *(f"{k}_{a}" for k in ("rms", "max", "iae") for a in AXES),
    "path_rms",
    "path_max",
    *(f"settle_{a}" for a in AXES),
    "settle_path",
    "event_t",
    *(f"recovery_{a}" for a in AXES),
    "recovery_path",
    "saturated_s",
    "convicted",
    "false_convictions",
    "detection_delay_s",
    *(f"{k}_{a}" for k in ("control_rms", "nav_rms", "nav_max") for a in AXES),
)
"""Every key ``run_metrics`` returns, in table order."""


def _time(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def run_metrics(log: RunLog, scenario: Scenario, thruster_names: tuple[str, ...]) -> dict:
    """The figures of one run (see the module doc); JSON-ready."""
    t = log.t
    e = log.tracking_error()
    out: dict = {}
    for i, axis in enumerate(AXES):
        a = np.abs(e[:, i])
        out[f"rms_{axis}"] = float(np.sqrt(np.mean(a**2)))
        out[f"max_{axis}"] = float(np.max(a))
        out[f"iae_{axis}"] = float(np.trapezoid(a, t))
    path = np.sqrt(np.sum(e[:, :3] ** 2, axis=1))
    out["path_rms"] = float(np.sqrt(np.mean(path**2)))
    out["path_max"] = float(np.max(path))
    for i, axis in enumerate(AXES):
        out[f"settle_{axis}"] = _time(settling_time(t, e[:, i], SETTLING_BAND[i]))
    out["settle_path"] = _time(settling_time(t, path, PATH_BAND_M))
    event = disturbing_event(scenario.events)
    out["event_t"] = float(event.t) if event is not None else None
    for i, axis in enumerate(AXES):
        rec = settling_time(t, e[:, i], SETTLING_BAND[i], event.t) if event else math.nan
        out[f"recovery_{axis}"] = _time(rec)
    out["recovery_path"] = _time(settling_time(t, path, PATH_BAND_M, event.t)) if event else None
    h = float(t[1] - t[0]) if t.size > 1 else 0.0
    out["saturated_s"] = float(np.count_nonzero(log.saturated) * h)
    out.update(_convictions(log, scenario, thruster_names))
    control, navigation = np.abs(log.control_error()), np.abs(log.navigation_error())
    for i, axis in enumerate(AXES):
        out[f"control_rms_{axis}"] = float(np.sqrt(np.mean(control[:, i] ** 2)))
        out[f"nav_rms_{axis}"] = float(np.sqrt(np.mean(navigation[:, i] ** 2)))
        out[f"nav_max_{axis}"] = float(np.max(navigation[:, i]))
    return out


def _convictions(log: RunLog, scenario: Scenario, names: tuple[str, ...]) -> dict:
    """Which thrusters the monitor convicted, how many wrongly, and how soon it found the first
    failed one (from the fault's time to its conviction)."""
    faults: dict[int, float] = {}
    for e in scenario.events:
        if isinstance(e, ThrusterFault) and e.efficiency <= FAILED_EFFICIENCY:
            i = e.index_in(names)
            faults[i] = min(faults.get(i, math.inf), e.t)
    convicted = [names[f.index] for f in log.thruster_failures]
    wrong = sum(1 for f in log.thruster_failures if f.index not in faults or f.t < faults[f.index])
    delays = [
        f.t - faults[f.index]
        for f in log.thruster_failures
        if f.index in faults and f.t >= faults[f.index]
    ]
    return {
        "convicted": "+".join(convicted),
        "false_convictions": wrong,
        "detection_delay_s": float(min(delays)) if delays else None,
    }


def run_digest(log: RunLog) -> str:
    """A fingerprint of the trajectory and the thrust: equal exactly when two runs flew the
    same numbers, bit for bit (another NumPy or libm shows here first)."""
    h = hashlib.sha256()
    for a in (log.t, log.truth, log.thrust):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]
