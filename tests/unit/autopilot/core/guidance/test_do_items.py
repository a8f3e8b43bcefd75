"""The DO and CONDITION items: delays, dropped items, relative yaw."""

from __future__ import annotations

import numpy as np
import pytest

from autopilot.core.guidance.reports import ReportKind
from autopilot.core.mission.items import (
    ChangeSpeed,
    ConditionDelay,
    ConditionYaw,
    Mission,
    Waypoint,
)
from tests.unit.autopilot.core.guidance.flights import (
    DEG,
    LIMITS,
    assert_consistent_and_limited,
    fly_ideal,
    texts,
    wrapped,
)


def delayed_speed_change(delay: float, leg: float) -> Mission:
    """A waypoint, CONDITION_DELAY ``delay`` s, 1 m/s, then a ``leg`` m leg and a 30 m one."""
    return Mission(
        (
            Waypoint(0, (1.0, 0.0, 1.0), 0.0, 0.5),
            ConditionDelay(1, delay),
            ChangeSpeed(2, 1.0),
            Waypoint(3, (1.0 + leg, 0.0, 1.0), 0.0, 0.5),
            Waypoint(4, (1.0 + leg, 30.0, 1.0), 0.0, 0.5),
        )
    )


def test_condition_delay_holds_back_the_items_after_it_while_the_next_leg_flies():
    """AP_Mission's do queue: CONDITION_DELAY delays DO_CHANGE_SPEED, not the waypoint after
    it; the speed arrives during that leg, so it applies from the next one on."""
    mission = delayed_speed_change(5.0, 20.0)
    f = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    started, reached = f.times(ReportKind.ITEM_STARTED), f.times(ReportKind.ITEM_REACHED)
    assert started[3] == reached[0]  # the waypoint did not wait
    assert reached[1] - started[3] == pytest.approx(5.0, abs=0.02)
    assert reached[2] == reached[1]  # the speed change followed the delay at once
    speed = np.linalg.norm(f.vel[:, :3], axis=1)
    assert speed[(f.t > started[3]) & (f.t < started[4])].max() == pytest.approx(0.5)
    assert speed[f.t > started[4]].max() == pytest.approx(1.0)
    assert any("next leg" in t for t in texts(f, ReportKind.NOTICE))


def test_do_items_still_waiting_when_their_leg_is_done_are_dropped_and_said():
    mission = delayed_speed_change(100.0, 1.0)
    f = fly_ideal(mission, (0.0, 0.0, 1.0, 0.0))
    assert 2 not in f.times(ReportKind.ITEM_REACHED)  # never ran
    assert np.linalg.norm(f.vel[:, :3], axis=1).max() == pytest.approx(0.5)
    assert any("item 1" in t and "cut short" in t for t in texts(f, ReportKind.WARNING))


@pytest.mark.parametrize("turn, rate", [(150.0, None), (-150.0, 5.0), (400.0, None)])
def test_relative_yaw_turns_from_the_heading_being_tracked(turn, rate):
    rate_rad = None if rate is None else rate * DEG
    mission = Mission(
        (
            ConditionYaw(0, turn * DEG, relative=True, rate=rate_rad),
            ChangeSpeed(1, 0.3),
            Waypoint(2, (2.0, 0.0, 0.0), 0.0, 0.5),
        )
    )
    start_heading = 20.0 * DEG
    f = fly_ideal(mission, (0.0, 0.0, 0.0, start_heading))
    expected = wrapped(np.array(start_heading + turn * DEG))
    assert f.pos[-1, 3] == pytest.approx(float(expected))
    assert np.abs(f.vel[:, 3]).max() <= (rate_rad or LIMITS.yaw_rate) + 1e-9
    reached = f.times(ReportKind.ITEM_REACHED)
    assert reached[1] == reached[0]  # the speed change waited for the heading
    done = f.t >= reached[0]
    assert np.all(np.abs(wrapped(f.pos[done, 3] - expected)) <= 2.0 * DEG)
    assert_consistent_and_limited(f, LIMITS, LIMITS.cruise_speed)
