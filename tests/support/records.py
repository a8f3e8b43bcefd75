"""Bus records to publish, with every kind of value a field can hold."""

from __future__ import annotations

import dataclasses
import math

from auvlink.topics import (
    ControlCommand,
    ControlSetpoint,
    NavEstimate,
    NavInnovation,
    PoseInFrame,
    PowerStatus,
    SimTruth,
    VehicleStatus,
)

NAN = math.nan


def sample(record_type):
    """A record of each type with a NaN or infinity in it wherever a float can hold one."""
    examples = {
        SimTruth: SimTruth(1.5, 1.0, NAN, 3.0, 0.5, math.inf, 0.0, -math.inf, 0.1),
        NavEstimate: NavEstimate(
            2.0, NAN, 2.0, 3.0, 0.1, 0.2, NAN, 0.0, 0.0, "filter", 1e-4, *([NAN] * 12)
        ),
        NavInnovation: NavInnovation(2.5, "usbl", NAN, "gated", (0.5, NAN, math.inf), 40.0, NAN),
        ControlSetpoint: ControlSetpoint(3.0, *([0.25] * 11), NAN),
        ControlCommand: ControlCommand(4.0, 1.0, 2.0, 3.0, NAN, (0.5, -1.0, NAN, 1.0), True),
        VehicleStatus: VehicleStatus(5.0, "AUTO", 3, True, 2, "", 10.0, NAN, 4, ("front-right",)),
        PoseInFrame: PoseInFrame.from_ned(6.25, 1.0, 2.0, 3.0, 0.0),
        PowerStatus: PowerStatus(8.0, 47.5, NAN, 1200.0, -1, "low"),
    }
    if record_type in examples:
        return examples[record_type]
    n = len(dataclasses.fields(record_type))
    return record_type(7.0, *([NAN] * (n - 1)))
