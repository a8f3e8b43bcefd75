"""The random inputs of a campaign spec: the displacement at arming (``[initial]``) and the
``[[event]]`` tables, whose fields may be drawn and whose presence may be (``probability``).

Every event is parsed with each drawn field at the ends of its range when the spec loads, so a
range that leaves the field's valid values is refused then, not a thousand runs later.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from auvlink.vehicle import VehicleParams
from campaign.distributions import Distribution, substitute, unknown_distribution, walk
from campaign.spec_errors import SpecFieldError
from sitl.scenario import EVENT_TYPES, EventFieldError, parse_event

INITIAL_KEYS = ("dx", "dy", "dz", "dpsi_deg")
OWN_PROBABILITY = ("usbl-outliers",)
"""Event types with a field of their own named ``probability`` (the share of outliers): their
presence in a draw is given as ``presence`` instead."""


@dataclass(frozen=True)
class Input:
    """A random dimension of the campaign: a drawn field, or an event's presence.

    ``path`` locates it in the spec document (``("event", 2, "scale", "m11")``, events from 1);
    ``name`` is how tables and reports call it (``event2.parameters.scale.m11``).
    """

    name: str
    path: tuple
    distribution: Distribution | None
    """None for an event's presence (drawn against its probability)."""
    probability: float = 1.0


@dataclass(frozen=True)
class EventTemplate:
    """An [[event]] table of the spec: fixed fields as they are, drawn ones as Distributions."""

    number: int
    kind: str
    table: dict
    probability: float = 1.0


def parse_initial(table: Any, inputs: list[Input]) -> dict:
    if not isinstance(table, dict):
        raise SpecFieldError(
            ("initial",), "must be a table like [initial] with dx, dy, dz, dpsi_deg"
        )
    for key, value in table.items():
        if key not in INITIAL_KEYS:
            raise SpecFieldError(("initial", key), f"is not an offset ({', '.join(INITIAL_KEYS)})")
        found = list(walk(value, ("initial", key)))
        if found:
            path, dist = found[0]
            if dist.kind == "choice" and any(isinstance(p, str) for p in dist.params):
                raise SpecFieldError(path, "must draw numbers")
            inputs.append(Input(".".join(path), path, dist))
        elif (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise SpecFieldError(
                ("initial", key),
                unknown_distribution(value) or f"must be a number or a distribution, got {value!r}",
            )
    return dict(table)


def parse_events(tables: Any, vehicle: VehicleParams, inputs: list[Input]) -> list[EventTemplate]:
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise SpecFieldError(("event",), "events must be [[event]] tables")
    out = []
    for n, raw in enumerate(tables, start=1):
        table = dict(raw)
        kind = table.get("type")
        if not isinstance(kind, str) or kind not in EVENT_TYPES:
            raise SpecFieldError(
                ("event", n, "type"),
                f"must be one of {', '.join(EVENT_TYPES)}, got {kind!r}",
            )
        key = "presence" if kind in OWN_PROBABILITY else "probability"
        if key == "probability" and "presence" in table:
            raise SpecFieldError(
                ("event", n, "presence"), f"is for {', '.join(OWN_PROBABILITY)}: use probability"
            )
        probability = table.pop(key, 1.0)
        if (
            isinstance(probability, bool)
            or not isinstance(probability, int | float)
            or not 0.0 < probability <= 1.0
        ):
            own = f" ({kind}'s presence in a draw)" if key == "presence" else ""
            raise SpecFieldError(("event", n, key), f"must be in (0, 1]{own}, got {probability!r}")
        label = f"event{n}.{kind}"
        if probability < 1.0:
            inputs.append(Input(f"{label}.present", ("event", n, key), None, float(probability)))
        drawn = []
        for key, value in table.items():
            for path, dist in walk(value, ("event", n, key)):
                drawn.append((path, dist))
                inputs.append(Input(f"{label}." + ".".join(str(p) for p in path[2:]), path, dist))
        _check_event(n, table, drawn, vehicle)
        out.append(EventTemplate(n, kind, table, float(probability)))
    return out


def _check_event(
    n: int, table: dict, drawn: list[tuple[tuple, Distribution]], vehicle: VehicleParams
) -> None:
    """Parse the event with each drawn field at each of its extremes, the others at their
    first: every value a draw can reach at the ends of its range must make a valid event."""
    first = {path: dist.probes()[0] for path, dist in drawn}
    by_path = dict(drawn)
    trials = [first] + [
        {**first, path: probe} for path, dist in drawn for probe in dist.probes()[1:]
    ]
    for values in trials:
        concrete = {k: substitute(v, values, ("event", n, k)) for k, v in table.items()}
        try:
            parse_event(concrete, vehicle)
        except EventFieldError as exc:
            field_path = ("event", n, *exc.field.split("."))
            dist = by_path.get(field_path)
            if dist is None:
                written = _value_at(table, field_path[2:])
                raise SpecFieldError(
                    field_path, unknown_distribution(written) or exc.problem
                ) from None
            at = values[field_path]
            shown = repr(at) if isinstance(at, str) else f"{at:g}"
            raise SpecFieldError(
                field_path, f"{exc.problem} (a draw of {dist.describe()} reaches {shown})"
            ) from None


def _value_at(table: dict, keys: tuple) -> Any:
    """The value the spec wrote at ``keys`` in an event table (None where there is none)."""
    value: Any = table
    for key in keys:
        if not isinstance(value, dict):
            return None
        value = value.get(key)
    return value
