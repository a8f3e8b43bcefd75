"""The gain grid of a campaign spec: ``[gains.all]`` and ``[gains.AXIS]`` tables of lists,
swept as the product of every list."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

from autopilot.core.defaults import AXES
from campaign.spec_errors import SpecFieldError

GAIN_KEYS = ("wc", "w0", "b0", "b0_scale")


@dataclass(frozen=True)
class GainPoint:
    """One point of the gain grid: per axis, the values that replace the nominal ones."""

    index: int
    values: tuple[tuple[str, str, float], ...]
    """(axis, key, value) with key wc, w0, b0 or b0_scale; empty: the nominal gains."""

    def as_dict(self) -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {}
        for axis, key, value in self.values:
            out.setdefault(axis, {})[key] = value
        return out

    def label(self) -> str:
        return " ".join(f"{a}.{k}={v:g}" for a, k, v in self.values) or "nominal"


def parse_gains(doc: Any) -> tuple[GainPoint, ...]:
    """The grid of gain points: the product of every list in [gains.AXIS] tables."""
    if not isinstance(doc, dict):
        raise SpecFieldError(("gains",), "must be tables like [gains.all] or [gains.x]")
    axes_known = ("all", *AXES)
    dims: list[tuple[str, str, list[float]]] = []
    for axis, table in doc.items():
        if axis not in axes_known:
            raise SpecFieldError(("gains", axis), f"is not an axis ({', '.join(axes_known)})")
        if not isinstance(table, dict):
            raise SpecFieldError(("gains", axis), "must be a table like { wc = [1.0, 2.0] }")
        for key, value in table.items():
            path = ("gains", axis, key)
            if key not in GAIN_KEYS:
                raise SpecFieldError(path, f"is not a gain ({', '.join(GAIN_KEYS)})")
            if axis == "all" and key == "b0":
                raise SpecFieldError(path, "b0 differs per axis (1/m): give b0_scale under all")
            values = value if isinstance(value, list) else [value]
            if not values:
                raise SpecFieldError(path, "must list at least one value")
            for v in values:
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise SpecFieldError(path, f"must be a number or a list of numbers, got {v!r}")
                if not (math.isfinite(v) and v > 0):
                    raise SpecFieldError(path, f"must be above 0, got {v!r}")
            if len(set(values)) != len(values):
                raise SpecFieldError(path, f"lists a value twice: {values}")
            dims.append((axis, key, [float(v) for v in values]))
    overlap = _overlapping(dims)
    if overlap:
        raise SpecFieldError(("gains", overlap[0], overlap[1]), "is also given under gains.all")
    points = []
    for index, combo in enumerate(itertools.product(*(d[2] for d in dims))):
        values = tuple((axis, key, v) for (axis, key, _), v in zip(dims, combo, strict=True))
        points.append(GainPoint(index, values))
    return tuple(points)


def _overlapping(dims: list[tuple[str, str, list[float]]]) -> tuple[str, str] | None:
    shared = {key for axis, key, _ in dims if axis == "all"}
    for axis, key, _ in dims:
        if axis != "all" and (key in shared or (key == "b0" and "b0_scale" in shared)):
            return axis, key
    for axis in AXES:
        keys = {key for a, key, _ in dims if a == axis}
        if {"b0", "b0_scale"} <= keys:
            return axis, "b0_scale"
    return None
