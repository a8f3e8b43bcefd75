"""Flight modes, one module each (as ArduSub keeps ``mode_<name>.cpp``).

A mode is entered with the pose to start from (the reference being tracked, so nothing steps)
and then gives, each control tick, a ``Setpoint``: the reference the loops track, and the
pilot's body-frame forces on the axes the pilot drives directly. An axis the pilot drives has
NaN in the reference (the bus then shows it as not controlled, as PX4 marks setpoints) and a
force in ``pilot``; the other axes have a force of NaN. Horizontal x and y are driven together.

``MODES`` maps each ArduSub mode number this vehicle flies to its class, gathered from this
package's modules (a number two classes claim is an error at import). A mode's module docstring
says first what the vehicle does in it, its class docstring what the sticks do there
(docs/interfaces.md shows both).
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass

from autopilot.core.guidance.heading import WpYawBehavior
from autopilot.core.mission.limits import MissionLimits
from autopilot.core.pilot import PilotInput
from autopilot.core.trajectory import Axes, ReferenceSample
from auvlink.mavlink.modes import Mode

NAN = float("nan")
FREE: Axes = (NAN, NAN, NAN, NAN)
"""No reference on any axis, or no pilot force on any axis."""


@dataclass(frozen=True)
class ModeContext:
    """What every mode may use: the limits, the pilot's sticks, the thrust available."""

    limits: MissionLimits
    pilot: PilotInput
    capacity: Axes
    """The largest body-frame force (N) and moment (N m) of each axis: a full stick."""
    wp_yaw_behavior: WpYawBehavior = WpYawBehavior.NEXT_WAYPOINT
    """WP_YAW_BEHAVIOR: the heading on mission legs without a set heading."""


@dataclass(slots=True)
class Setpoint:
    """One tick's demand: the reference, and the pilot's forces on the axes it drives."""

    ref: ReferenceSample
    pilot: Axes | None = None


def _gather() -> dict[Mode, type]:
    table: dict[Mode, type] = {}
    for name in sorted(info.name for info in pkgutil.iter_modules(__path__)):
        module = importlib.import_module(f"{__name__}.{name}")
        for cls in vars(module).values():
            if not (isinstance(cls, type) and cls.__module__ == module.__name__):
                continue
            number = getattr(cls, "number", None)
            if isinstance(number, Mode):
                if number in table:
                    raise ImportError(f"mode {number.name} has two classes ({name})")
                table[number] = cls
    return table


MODES = _gather()
"""Every mode this vehicle flies, by its ArduSub number."""
