"""Tracking-error metrics shared by the paper tools and the log summary."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SETTLING_BAND = (0.05, 0.05, 0.05, 0.01)
"""The paper table's bands per axis (x, y, z in m, psi in rad): settled or recovered once the
error enters the band and stays there."""
PATH_BAND_M = 0.05
"""The band of the 3-D position error (m), the same 5 cm."""


def settling_time(t: np.ndarray, error: np.ndarray, tolerance: float, t0: float = 0.0) -> float:
    """Time from ``t0`` until |error| enters ``tolerance`` and stays there; NaN if it never does."""
    mask = t >= t0
    tt, e = t[mask], np.abs(error[mask])
    if tt.size == 0:
        return float("nan")
    outside = np.flatnonzero(e > tolerance)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == tt.size - 1:
        return float("nan")
    return float(tt[last + 1] - t0)


@dataclass(frozen=True)
class ErrorStats:
    """One axis' tracking error: settling, then RMS and max after settling, IAE over all."""

    settling: float
    rms: float
    max: float
    iae: float


def error_stats(t: np.ndarray, error: np.ndarray, tolerance: float, t0: float = 0.0) -> ErrorStats:
    """Statistics of one axis' error from ``t0``; RMS and max over the settled part only."""
    mask = t >= t0
    tt, e = t[mask], error[mask]
    ts = settling_time(t, error, tolerance, t0)
    settled = tt >= t0 + (ts if np.isfinite(ts) else np.inf)
    tail = e[settled]
    rms = float(np.sqrt(np.mean(tail**2))) if tail.size else float("nan")
    peak = float(np.max(np.abs(tail))) if tail.size else float("nan")
    iae = float(np.trapezoid(np.abs(e), tt)) if tt.size > 1 else 0.0
    return ErrorStats(ts, rms, peak, iae)
