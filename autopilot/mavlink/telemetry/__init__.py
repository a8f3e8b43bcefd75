"""Telemetry: one module per MAVLink message the vehicle sends on its own.

Each module names its ``MESSAGE``, declares its default ``STREAM`` (rate in simulation time,
cap in wall time; None for a message sent only on request) and has ``build(onboard)``, which
returns the message or None while there is nothing to report; its docstring's first paragraph
says what the message holds (docs/interfaces.md shows it). This package gathers them, so adding
a message is adding its module here; a message two modules declare is an error at import.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from types import ModuleType
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

Builder = Callable[["Onboard"], "mavlink.MAVLink_message | None"]


def _gather() -> dict[str, ModuleType]:
    table: dict[str, ModuleType] = {}
    for name in sorted(info.name for info in pkgutil.iter_modules(__path__)):
        module = importlib.import_module(f"{__name__}.{name}")
        if module.MESSAGE in table:
            raise ImportError(
                f"{module.MESSAGE} has two modules ({table[module.MESSAGE].__name__}, {name})"
            )
        table[module.MESSAGE] = module
    return table


MODULES = _gather()
"""Every message module, by the name of the message it builds."""
BUILDERS: dict[str, Builder] = {name: m.build for name, m in MODULES.items()}
"""Every message the vehicle can send on its own, by name."""
DEFAULT_STREAMS: tuple[Stream, ...] = tuple(
    m.STREAM for m in MODULES.values() if m.STREAM is not None
)
"""What is streamed without being asked for."""


def build(name: str, onboard: Onboard) -> mavlink.MAVLink_message | None:
    """The message ``name`` now, or None if the vehicle has none to send."""
    builder = BUILDERS.get(name)
    return builder(onboard) if builder is not None else None
