"""Parameter declarations, made beside the code that reads each parameter, and bound to it.

As ArduPilot's ``AP_GROUPINFO`` and PX4's ``DEFINE_PARAMETERS`` do, a module that reads
parameters declares them next to that code: name, default, range, units, one line of
description, and the field of its owner (an object of the core) the value sets, with an
optional converter (an enum, a unit). An owner lists its declarations in ``parameters()``;
``apply_parameter`` sets any declared one generically, so a name is never applied to another
name's field, and an unknown name is refused. A field that must act when it changes (a gain
that retunes an observer) is a property whose setter does so and raises ValueError to refuse
the value. The parameter service gathers the owners, keeps the values, speaks the MAVLink
parameter protocol and saves the file, so adding a parameter touches one file: its owner's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

NAME_MAX = 16
"""MAVLink's PARAM_VALUE.param_id holds 16 characters."""

Converter = Callable[..., Any]
"""A value's converter: a function of the float, or an enum class (its member of that value)."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: MAVLink name, default, inclusive range, units, what it does, and the
    owner's field it sets (a dotted path; a mapping's key is one step) through ``convert``."""

    name: str
    default: float
    min: float
    max: float
    units: str
    description: str
    integer: bool = False
    field: str = ""
    convert: Converter | None = None

    def field_value(self, value: float) -> Any:
        """What the owner's field holds for the parameter value ``value``."""
        return value if self.convert is None else self.convert(value)


def declare(
    name: str,
    default: float,
    min: float,
    max: float,
    units: str,
    description: str,
    *,
    field: str,
    convert: Converter | None = None,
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
    if not field or not all(part.isidentifier() for part in field.split(".")):
        raise ValueError(f"parameter {name}: name the owner's field it sets, got {field!r}")
    return ParamSpec(name, default, min, max, units, description, integer, field, convert)


class ParamOwner(Protocol):
    """What owns parameters: it declares them, each bound to one of its fields."""

    def parameters(self) -> Sequence[ParamSpec]:
        """The declarations, each with its default as this owner was built."""
        ...


def spec_named(owner: ParamOwner, name: str) -> ParamSpec:
    """The owner's declaration of ``name``; ValueError naming what it declares if none."""
    specs = owner.parameters()
    for spec in specs:
        if spec.name == name:
            return spec
    declared = ", ".join(s.name for s in specs)
    raise ValueError(f"{type(owner).__name__} has no parameter {name!r} (it has {declared})")


def _step(obj: Any, part: str) -> Any:
    return obj[part] if isinstance(obj, Mapping) else getattr(obj, part)


def _target(owner: ParamOwner, spec: ParamSpec) -> tuple[Any, str]:
    *path, attr = spec.field.split(".")
    obj: Any = owner
    for part in path:
        obj = _step(obj, part)
    return obj, attr


def field_of(owner: ParamOwner, name: str) -> Any:
    """The value of the field parameter ``name`` sets."""
    obj, attr = _target(owner, spec_named(owner, name))
    return getattr(obj, attr)


def apply_parameter(owner: ParamOwner, name: str, value: float) -> None:
    """Set the field ``name`` is bound to; ValueError (saying why) refuses it, changing nothing.

    An unknown name, a value the converter does not take (an enum's missing member) or one the
    field's setter refuses."""
    spec = spec_named(owner, name)
    obj, attr = _target(owner, spec)
    try:
        new = spec.field_value(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: {value!r} cannot be used: {exc}") from None
    setattr(obj, attr, new)


def apply_defaults(owner: ParamOwner) -> None:
    """Every declared field at its parameter's default."""
    for spec in owner.parameters():
        apply_parameter(owner, spec.name, spec.default)
