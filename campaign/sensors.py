"""The navigation sensors a campaign draws (``[sensors]``, with ``nav = "sensors"``).

The table mirrors the vehicle file's ``[sensors]`` section (auvlink/vehicle.py,
docs/navigation.md): ``seafloor_depth`` and one table per sensor (``imu``, ``compass``,
``pressure``, ``dvl``, ``gps``, ``usbl``) whose fields replace the vehicle file's, each a
number or a distribution::

    [sensors]
    seafloor_depth = 60.0
    [sensors.usbl]
    noise = { uniform = [0.3, 1.0] }     # m per axis at zero range
    outlier_probability = { uniform = [0.0, 0.05] }

A draw's vehicle is the vehicle file with these values put in (``vehicle_with``), so a worker
flies it from its text as every other case. When the spec loads, the vehicle is built with
each drawn field at each end of its range, the others at their first: a range that leaves the
field's bounds (each sensor spec's in auvlink/vehicle.py) is refused then, with the vehicle
file's own message.
"""

from __future__ import annotations

import copy
import dataclasses
import tomllib
from typing import Any

import tomli_w

from auvlink.vehicle import SENSOR_NAMES, SensorsSpec, VehicleFileError, parse_vehicle
from campaign.distributions import Distribution, substitute, unknown_distribution, walk
from campaign.inputs import Input
from campaign.spec_errors import SpecFieldError

SEAFLOOR = "seafloor_depth"
FIELDS = {
    name: tuple(f.name for f in dataclasses.fields(getattr(SensorsSpec(), name)))
    for name in SENSOR_NAMES
}
"""Each sensor's fields, as its vehicle-file table has them."""


def parse_sensors(table: Any, vehicle_text: str, inputs: list[Input]) -> dict:
    """The ``[sensors]`` table checked; its drawn fields appended to ``inputs``."""
    if not isinstance(table, dict):
        raise SpecFieldError(("sensors",), "must be a table like [sensors.usbl]")
    drawn: list[tuple[tuple, Distribution]] = []
    for key, value in table.items():
        if key == SEAFLOOR:
            _field(("sensors", key), value, drawn)
            continue
        if key not in FIELDS:
            known = ", ".join((SEAFLOOR, *FIELDS))
            raise SpecFieldError(("sensors", key), f"is not a sensor or field ({known})")
        if not isinstance(value, dict):
            raise SpecFieldError(("sensors", key), f"must be a table like [sensors.{key}]")
        for name, field_value in value.items():
            if name not in FIELDS[key]:
                known = ", ".join(FIELDS[key])
                raise SpecFieldError(("sensors", key, name), f"is not a field of {key} ({known})")
            _field(("sensors", key, name), field_value, drawn)
    inputs.extend(Input(".".join(path), path, dist) for path, dist in drawn)
    _check(table, drawn, vehicle_text)
    return dict(table)


def vehicle_with(vehicle_text: str, sensors: dict) -> str:
    """The vehicle file's text with the concrete ``sensors`` values in its [sensors]."""
    if not sensors:
        return vehicle_text
    doc = tomllib.loads(vehicle_text)
    merged = copy.deepcopy(doc.get("sensors", {}))
    for key, value in sensors.items():
        if isinstance(value, dict):
            merged.setdefault(key, {}).update(value)
        else:
            merged[key] = value
    doc["sensors"] = merged
    return tomli_w.dumps(doc)


def concrete(table: dict, values: dict[tuple, Any]) -> dict:
    """The table with each drawn field at its value in ``values`` (path -> value)."""
    return {k: substitute(v, values, ("sensors", k)) for k, v in table.items()}


def _field(path: tuple, value: Any, drawn: list[tuple[tuple, Distribution]]) -> None:
    found = list(walk(value, path))
    if found:
        if found[0][1].kind == "choice" and any(isinstance(p, str) for p in found[0][1].params):
            raise SpecFieldError(path, "must draw numbers")
        drawn.extend(found)
        return
    if isinstance(value, list) and all(_is_number(v) for v in value):
        return  # a vector field (a bias, the earth's field), as the vehicle file gives it
    if not _is_number(value):
        problem = f"must be a number or a distribution, got {value!r}"
        raise SpecFieldError(path, unknown_distribution(value) or problem)


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float)


def _check(table: dict, drawn: list[tuple[tuple, Distribution]], vehicle_text: str) -> None:
    """Build the vehicle with every drawn field at each of its ends (module docstring)."""
    first = {path: dist.probes()[0] for path, dist in drawn}
    trials = [first] + [
        {**first, path: probe} for path, dist in drawn for probe in dist.probes()[1:]
    ]
    by_path = dict(drawn)
    for values in trials:
        try:
            parse_vehicle(vehicle_with(vehicle_text, concrete(table, values)), "the draw's vehicle")
        except VehicleFileError as exc:
            path = tuple(exc.field.split(".")) if exc.field else ("sensors",)
            dist = by_path.get(path)
            problem = str(exc.problem) if hasattr(exc, "problem") else str(exc)
            if dist is not None:
                at = values[path]
                problem += f" (a draw of {dist.describe()} reaches {at:g})"
            raise SpecFieldError(path if path[0] == "sensors" else ("sensors",), problem) from None
