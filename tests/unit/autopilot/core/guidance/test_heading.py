"""Heading plans: a heading change while the path turns stays smooth."""

from __future__ import annotations

import pytest

from autopilot.core.guidance.reports import ReportKind
from autopilot.core.mission.items import (
    ConditionDelay,
    ConditionYaw,
    LoiterTurns,
    Mission,
)
from tests.unit.autopilot.core.guidance.flights import (
    DEG,
    LIMITS,
    assert_consistent_and_limited,
    fly_ideal,
)


def test_a_heading_change_during_a_turning_path_is_smooth():
    """A CONDITION_YAW after a delay lands mid-helix, while the heading follows the path:
    the turn onto it first brings the heading's rate to zero, within the limits."""
    mission = Mission(
        (
            ConditionDelay(0, 20.0),
            ConditionYaw(1, 100.0 * DEG),
            LoiterTurns(2, (0.0, 0.0), 1.0, 4.0, 3.0),
        )
    )
    f = fly_ideal(mission, (4.0, 0.0, 1.0, 90.0 * DEG))
    turned = f.times(ReportKind.ITEM_REACHED)[1]
    assert 20.0 < turned < f.times(ReportKind.ITEM_REACHED)[2]
    assert f.pos[-1, 3] == pytest.approx(100.0 * DEG)
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)
