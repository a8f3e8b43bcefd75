"""Telemetry: one module per MAVLink message the vehicle sends on its own.

Each module names its ``MESSAGE``, declares its default ``STREAM`` (rate in simulation time,
cap in wall time; None for a message sent only on request) and has ``build(onboard)``, which
returns the message or None while there is nothing to report. This package gathers them, so
adding a message is adding its module here.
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


def _modules() -> list[ModuleType]:
    names = sorted(info.name for info in pkgutil.iter_modules(__path__))
    return [importlib.import_module(f"{__name__}.{name}") for name in names]


_MODULES = _modules()
BUILDERS: dict[str, Builder] = {m.MESSAGE: m.build for m in _MODULES}
"""Every message the vehicle can send on its own, by name."""
DEFAULT_STREAMS: tuple[Stream, ...] = tuple(m.STREAM for m in _MODULES if m.STREAM is not None)
"""What is streamed without being asked for."""


def build(name: str, onboard: Onboard) -> mavlink.MAVLink_message | None:
    """The message ``name`` now, or None if the vehicle has none to send."""
    builder = BUILDERS.get(name)
    return builder(onboard) if builder is not None else None
