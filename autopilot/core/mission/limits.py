"""What a mission may ask of the vehicle: its speeds, accelerations, depth and range."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from auvlink.vehicle import VehicleParams  # the type only: loading a vehicle is I/O


@dataclass(frozen=True)
class MissionLimits:
    """What a mission may ask of the vehicle, and the defaults guidance flies with.

    Speeds are along the path (m/s), with their acceleration (m/s^2) and jerk (m/s^3); yaw
    rate, acceleration and jerk in rad/s, rad/s^2 and rad/s^3.
    ``acceptance_radius`` serves waypoints whose param2 is 0 (the MAVLink "use the default")
    and the end of a helix. ``max_range`` keeps items within the flat-earth conversion's reach.
    """

    max_depth: float = 1200.0
    max_speed: float = 1.2
    cruise_speed: float = 0.5
    acceleration: float = 0.2
    jerk: float = 0.2
    yaw_rate: float = 0.3
    yaw_acceleration: float = 0.2
    yaw_jerk: float = 0.3
    acceptance_radius: float = 1.0
    max_range: float = 50_000.0

    def __post_init__(self) -> None:
        for name in (
            "max_depth",
            "max_speed",
            "cruise_speed",
            "acceleration",
            "jerk",
            "yaw_rate",
            "yaw_acceleration",
            "yaw_jerk",
            "acceptance_radius",
            "max_range",
        ):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"mission limit {name} must be positive, got {value!r}")
        if self.cruise_speed > self.max_speed:
            raise ValueError(
                f"cruise_speed {self.cruise_speed:g} m/s exceeds max_speed {self.max_speed:g} m/s"
            )

    @classmethod
    def for_vehicle(cls, vehicle: VehicleParams, **overrides: float) -> MissionLimits:
        """Limits with the vehicle file's maximum depth; other fields default or overridden."""
        return cls(**{"max_depth": vehicle.max_depth, **overrides})
