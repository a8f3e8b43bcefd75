"""Command handlers, one module per family of MAV_CMD.

Each module has ``HANDLERS``, a dict from MAV_CMD number to ``handler(onboard, msg) -> Reply``
(``autopilot.mavlink.command_service``); a handler's docstring says first what the command
does with its params (docs/interfaces.md shows it). This package gathers them, so adding a
command is adding it to its family's module (or a new module here); a number claimed twice is
an error at import.
"""

from __future__ import annotations

import importlib
import pkgutil

from autopilot.mavlink.command_service import Handler


def _gather() -> dict[int, Handler]:
    table: dict[int, Handler] = {}
    for name in sorted(info.name for info in pkgutil.iter_modules(__path__)):
        module = importlib.import_module(f"{__name__}.{name}")
        for command, handler in module.HANDLERS.items():
            if command in table:
                raise ImportError(f"MAV_CMD {command} has two handlers ({name})")
            table[command] = handler
    return table


HANDLERS = _gather()
"""Every command the vehicle knows, by MAV_CMD number."""
