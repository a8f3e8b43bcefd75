"""FRAME_CONFIG: the thruster layout, which the vehicle file fixes.

ArduSub mixes into the motors of the frame FRAME_CONFIG names (ArduSub/Parameters.cpp; a
reboot applies a change). Here the vehicle file's ``[thruster] frame`` and thruster list are
the layout the allocation flies, so FRAME_CONFIG reports the ArduSub frame they match (7,
custom, when they follow none), its range that one value: any other is refused out loud, the
vehicle cannot become another frame by a parameter.
"""

from __future__ import annotations

from autopilot.core.parameters import ParamSpec, apply_defaults, declare


class Frame:
    """The vehicle's frame as ArduSub numbers it."""

    def __init__(self, frame_config: int) -> None:
        self.specs = (
            declare(
                "FRAME_CONFIG", frame_config, frame_config, frame_config, "",
                "ArduSub frame of the thrusters (2 vectored 6DOF, 7 custom), the vehicle file's",
                integer=True, field="config",
            ),
        )  # fmt: skip
        self.config = frame_config
        apply_defaults(self)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return self.specs
