"""The distributions a campaign spec draws a field from, as the spec writes them.

``{ uniform = [low, high] }``, ``{ normal = [mean, sd] }`` (optionally with ``min`` and
``max``: truncated there), ``{ loguniform = [low, high] }`` (low > 0) and
``{ choice = [a, b, ...] }`` (numbers or strings, equally likely). How a unit-cube point
becomes a value of one is campaign/sampling.py's.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from campaign.spec_errors import SpecFieldError

DISTRIBUTIONS = ("uniform", "normal", "loguniform", "choice")


@dataclass(frozen=True)
class Distribution:
    """One drawn input: its kind, its parameters, and where it is in the spec."""

    kind: str
    params: tuple
    low: float = -math.inf
    """Truncation of a normal (``min``), else -inf."""
    high: float = math.inf

    def probes(self) -> tuple:
        """Values a draw can take at its extremes (all the choices): what the spec check tries."""
        if self.kind in ("uniform", "loguniform"):
            return self.params
        if self.kind == "normal":
            ends = tuple(v for v in (self.low, self.high) if math.isfinite(v))
            return (self.params[0], *ends)
        return self.params

    def describe(self) -> str:
        """As messages show it: ``normal [1, 0.1] truncated to [0.8, 1.2]``."""
        inner = ", ".join(repr(p) if isinstance(p, str) else f"{p:g}" for p in self.params)
        text = f"{self.kind} [{inner}]"
        if math.isfinite(self.low) or math.isfinite(self.high):
            text += f" truncated to [{self.low:g}, {self.high:g}]"
        return text


def parse_distribution(path: tuple, value: dict) -> Distribution:
    """An inline table that names a distribution, checked."""
    kinds = [k for k in value if k in DISTRIBUTIONS]
    if len(kinds) != 1:
        raise SpecFieldError(
            path, f"give one distribution of {', '.join(DISTRIBUTIONS)}, not {kinds}"
        )
    kind = kinds[0]
    allowed = {kind, "min", "max"} if kind == "normal" else {kind}
    for key in value:
        if key not in allowed:
            raise SpecFieldError((*path, key), f"is not a field of a {kind} distribution")
    params = value[kind]
    where = (*path, kind)
    if not isinstance(params, list):
        raise SpecFieldError(where, f"must be a list, got {params!r}")
    if kind == "choice":
        if not params or not all(
            isinstance(p, str) or (isinstance(p, int | float) and not isinstance(p, bool))
            for p in params
        ):
            raise SpecFieldError(
                where, f"must be a non-empty list of numbers or strings, got {params!r}"
            )
        return Distribution(kind, tuple(params))
    if len(params) != 2 or not all(
        isinstance(p, int | float) and not isinstance(p, bool) and math.isfinite(p) for p in params
    ):
        raise SpecFieldError(where, f"must be two finite numbers, got {params!r}")
    a, b = float(params[0]), float(params[1])
    if kind == "uniform" and not a < b:
        raise SpecFieldError(where, f"needs low < high, got [{a:g}, {b:g}]")
    if kind == "loguniform" and not 0 < a < b:
        raise SpecFieldError(where, f"needs 0 < low < high, got [{a:g}, {b:g}]")
    if kind == "normal":
        if not b > 0:
            raise SpecFieldError(where, f"needs a standard deviation above 0, got {b:g}")
        low, high = value.get("min", -math.inf), value.get("max", math.inf)
        for key, bound in (("min", low), ("max", high)):
            if isinstance(bound, bool) or not isinstance(bound, int | float):
                raise SpecFieldError((*path, key), f"must be a number, got {bound!r}")
        if not low < high:
            raise SpecFieldError((*path, "max"), f"must be above min, got {high:g} <= {low:g}")
        if not low <= a <= high:
            raise SpecFieldError(
                (*path, kind), f"mean {a:g} is outside [min, max] [{low:g}, {high:g}]"
            )
        return Distribution(kind, (a, b), float(low), float(high))
    return Distribution(kind, (a, b))


def unknown_distribution(value: Any) -> str | None:
    """What is wrong with a table shaped like a distribution, ``{ NAME = [...] }`` (with ``min``
    or ``max`` perhaps), whose NAME is none; None for any other value."""
    if not isinstance(value, dict):
        return None
    names = [k for k in value if k not in ("min", "max")]
    if len(names) != 1 or names[0] in DISTRIBUTIONS or not isinstance(value[names[0]], list):
        return None
    return f"unknown distribution '{names[0]}': one of {', '.join(DISTRIBUTIONS)}"


def walk(value: Any, path: tuple) -> Iterator[tuple[tuple, Distribution]]:
    """Every distribution inside a field's value, with its path, in the document's order."""
    if isinstance(value, dict):
        if any(k in DISTRIBUTIONS for k in value):
            yield path, parse_distribution(path, value)
            return
        for key, inner in value.items():
            yield from walk(inner, (*path, key))


def substitute(value: Any, values: dict[tuple, Any], path: tuple) -> Any:
    """``value`` with every distribution replaced by ``values[its path]``."""
    if isinstance(value, dict):
        if any(k in DISTRIBUTIONS for k in value):
            return values[path]
        return {k: substitute(v, values, (*path, k)) for k, v in value.items()}
    return value
