"""Thrust allocation: generalised body force (X, Y, Z, N) to per-thruster thrust, with limits.

The pseudo-inverse u = B^T (B B^T)^-1 tau gives the least-norm thrusts. Where a thruster would
exceed its limit the whole group it belongs to (horizontal or vertical) is scaled down, as
ArduSub's mixer does, so the force keeps its direction. The force the thrusters can really
produce is returned alongside: the controller feeds that, not the request, to its observers.
A failed thruster is a column removed; the allocation is recomputed without it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Column = tuple[float, float, float, float]
"""Four Python floats (X, Y, Z, N): a fixed-length tuple, unboxed where compiled."""


@dataclass(frozen=True)
class ThrusterGeometry:
    """What the autopilot knows of one thruster: its allocation column and thrust limit."""

    column: Column
    max_thrust: float
    vertical: bool


class Allocation:
    """Result of one allocation: thrust per thruster (N) and the force it produces.

    Made on every control tick: a slotted class, not a dataclass (as sitl's VehicleState)."""

    __slots__ = ("thrust", "force", "saturated")

    def __init__(self, thrust: tuple[float, ...], force: Column, saturated: bool) -> None:
        self.thrust = thrust
        self.force = force
        self.saturated = saturated


def _column(values: np.ndarray) -> Column:
    a, b, c, d = (float(v) for v in values)
    return a, b, c, d


class ThrustAllocator:
    """Least-norm allocation with group scaling; recomputed when thruster health changes."""

    def __init__(self, thrusters: Sequence[ThrusterGeometry]) -> None:
        if not thrusters:
            raise ValueError("a vehicle needs thrusters to be controlled")
        self.thrusters = tuple(thrusters)
        self._b = np.array([t.column for t in self.thrusters]).T
        self.healthy = [True] * len(self.thrusters)
        self._limits = [t.max_thrust for t in self.thrusters]
        self._inverse_limits = [0.0 if math.isinf(m) else 1.0 / m for m in self._limits]
        self._groups = [
            [i for i, t in enumerate(self.thrusters) if t.vertical == v] for v in (False, True)
        ]
        self._update_pinv()

    def set_health(self, healthy: Sequence[bool]) -> None:
        """Drop failed thrusters from the allocation (and restore recovered ones)."""
        if len(healthy) != len(self.thrusters):
            raise ValueError(f"expected {len(self.thrusters)} health flags")
        self.healthy = list(healthy)
        self._update_pinv()

    def _update_pinv(self) -> None:
        mask = np.array(self.healthy, dtype=float)
        b = self._b * mask
        pinv = np.linalg.pinv(b, rcond=1e-9)
        pinv[~np.array(self.healthy)] = 0.0
        self._pinv_rows: list[Column] = [_column(row) for row in pinv]
        self._b_cols: list[Column] = [_column(col) for col in b.T]
        self.rank = int(np.linalg.matrix_rank(b))

    def allocate(self, force: tuple[float, float, float, float]) -> Allocation:
        fx, fy, fz, fn = force
        thrust = [a * fx + b * fy + c * fz + d * fn for a, b, c, d in self._pinv_rows]
        saturated = False
        limits = self._limits
        for group in self._groups:
            scale = 1.0
            for i in group:
                t = abs(thrust[i])
                if t > limits[i] and limits[i] / t < scale:
                    scale = limits[i] / t
            if scale < 1.0:
                saturated = True
                for i in group:
                    thrust[i] *= scale
        X = Y = Z = N = 0.0
        for (a, b, c, d), t in zip(self._b_cols, thrust):  # noqa: B905 - one per thruster
            X += a * t
            Y += b * t
            Z += c * t
            N += d * t
        if not saturated:
            saturated = abs(X - fx) + abs(Y - fy) + abs(Z - fz) + abs(N - fn) > 1e-6 * (
                1.0 + abs(fx) + abs(fy) + abs(fz) + abs(fn)
            )
        return Allocation(tuple(thrust), (X, Y, Z, N), saturated)

    def normalised(self, thrust: Sequence[float]) -> list[float]:
        """Thrust as a fraction of each limit, -1..1 (zero for an unlimited thruster)."""
        return [
            t * k if -m <= t <= m else math.copysign(1.0, t)
            for t, m, k in zip(thrust, self._limits, self._inverse_limits)  # noqa: B905 - hot
        ]
