"""Mission limits: taken from the vehicle file, and refused when they make no sense."""

from __future__ import annotations

import pytest

from autopilot.core.mission.limits import MissionLimits
from auvlink.vehicle import load_vehicle


def test_limits_come_from_the_vehicle_and_are_checked():
    vehicle = load_vehicle("auv")
    assert MissionLimits.for_vehicle(vehicle).max_depth == vehicle.max_depth
    assert MissionLimits.for_vehicle(vehicle, max_speed=2.0).max_speed == 2.0
    with pytest.raises(ValueError, match="cruise_speed"):
        MissionLimits(max_speed=0.4, cruise_speed=0.5)
    with pytest.raises(ValueError, match="acceleration"):
        MissionLimits(acceleration=0.0)
