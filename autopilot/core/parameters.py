"""Parameter declarations, made beside the code that reads each parameter.

As ArduPilot's ``@Param`` tags and PX4's parameter files do, a module that reads parameters
declares them next to that code: name, default, range, units and one line of description.
An owner (an object of the core) lists its declarations in ``parameters()`` and takes a new
value in ``apply_parameter``, raising ValueError to refuse it. The parameter service gathers
the owners, keeps the values, speaks the MAVLink parameter protocol and saves the file, so
adding a parameter touches one file: its owner's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

NAME_MAX = 16
"""MAVLink's PARAM_VALUE.param_id holds 16 characters."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: MAVLink name, default, inclusive range, units and what it does."""

    name: str
    default: float
    min: float
    max: float
    units: str
    description: str
    integer: bool = False


def declare(
    name: str,
    default: float,
    min: float,
    max: float,
    units: str,
    description: str,
    *,
    integer: bool = False,
) -> ParamSpec:
    """A checked ParamSpec: a bad declaration is a programming error, caught at import."""
    if not 0 < len(name) <= NAME_MAX or not name.isascii() or not name.isprintable() or " " in name:
        raise ValueError(f"parameter name {name!r}: 1..{NAME_MAX} printable ASCII, no spaces")
    if not (math.isfinite(min) and math.isfinite(max) and min <= max):
        raise ValueError(f"parameter {name}: bounds [{min}, {max}] are not finite and ordered")
    if not (math.isfinite(default) and min <= default <= max):
        raise ValueError(f"parameter {name}: default {default!r} is not in [{min}, {max}]")
    if integer and not all(float(v).is_integer() for v in (default, min, max)):
        raise ValueError(f"parameter {name}: an integer parameter needs integer default and bounds")
    if not description:
        raise ValueError(f"parameter {name}: say in one line what it does")
    return ParamSpec(name, default, min, max, units, description, integer)


class ParamOwner(Protocol):
    """What owns parameters: it declares them and takes their values."""

    def parameters(self) -> Sequence[ParamSpec]:
        """The declarations, each with its default as this owner was built."""
        ...

    def apply_parameter(self, name: str, value: float) -> None:
        """Take a new value of one of its parameters; ValueError (saying why) refuses it."""
        ...
