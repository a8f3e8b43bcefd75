"""Telemetry streams: rates in simulation time, caps in wall time, and rates a ground station
sets (SET_MESSAGE_INTERVAL)."""

from __future__ import annotations

import pytest

from autopilot.mavlink.streams import Stream, StreamScheduler

_clock: dict[int, float] = {}


def _count(scheduler: StreamScheduler, name: str, sim_seconds: float, speed: float) -> int:
    """How often ``name`` is due over the next ``sim_seconds`` (the scheduler's time goes on
    from call to call), run at ``speed`` x the wall clock."""
    start = _clock.get(id(scheduler), 0.0)
    n, step = 0, 0.001
    for k in range(int(round(sim_seconds / step))):
        t = start + k * step
        n += name in scheduler.due(t, t / speed)
    _clock[id(scheduler)] = start + sim_seconds
    return n


def test_rates_are_in_simulation_time_and_capped_in_wall_time():
    s = StreamScheduler((Stream("ATTITUDE", 10.0, 20.0),))
    assert _count(s, "ATTITUDE", 10.0, 1.0) == 100
    fast = StreamScheduler((Stream("ATTITUDE", 10.0, 20.0),))
    assert _count(fast, "ATTITUDE", 100.0, 10.0) <= 20 * 10 + 1  # 10 s of wall at 20 Hz


def test_a_set_rate_replaces_the_default_and_zero_stops_and_none_restores():
    s = StreamScheduler((Stream("ATTITUDE", 10.0, 50.0), Stream("SYS_STATUS", 1.0, 2.0)))
    s.set_rate("ATTITUDE", 2.0)
    assert _count(s, "ATTITUDE", 10.0, 1.0) == 20
    assert s.interval_us("ATTITUDE") == 500_000
    s.set_rate("ATTITUDE", 0.0)
    assert _count(s, "ATTITUDE", 5.0, 1.0) == 0 and s.interval_us("ATTITUDE") == -1
    s.set_rate("ATTITUDE", None)
    assert s.interval_us("ATTITUDE") == 100_000
    assert _count(s, "SYS_STATUS", 10.0, 1.0) == 10  # the others untouched


def test_a_message_not_streamed_by_default_can_be_asked_for():
    s = StreamScheduler((Stream("ATTITUDE", 10.0),))
    assert s.interval_us("AUTOPILOT_VERSION") == -1
    s.set_rate("AUTOPILOT_VERSION", 1.0)
    assert _count(s, "AUTOPILOT_VERSION", 10.0, 1.0) == 10


def test_the_interval_reported_is_the_one_in_force_under_the_cap():
    """A 0.5 us request (2 MHz) runs at the 20 Hz cap: 50 000 us, never 0 ("not available")."""
    s = StreamScheduler((Stream("ATTITUDE", 10.0, 20.0),))
    s.set_rate("ATTITUDE", 1e6 / 0.5)
    assert _count(s, "ATTITUDE", 10.0, 1.0) == 200
    assert s.interval_us("ATTITUDE") == 50_000
    s.set_rate("ATTITUDE", 4.0)
    assert s.interval_us("ATTITUDE") == 250_000


class _Vehicle:
    """What a watched stream reads: a state that changes."""

    def __init__(self) -> None:
        self.state = ("MANUAL", False)


@pytest.mark.timeout(10)
def test_a_change_of_the_watched_state_sends_the_message_at_once_and_keeps_the_schedule():
    v = _Vehicle()
    s = StreamScheduler((Stream("HEARTBEAT", 1.0, 1.0, changes_with=lambda v: v.state),))
    sent = [round(t, 2) for t in (k * 0.01 for k in range(250)) if "HEARTBEAT" in s.due(t, t, v)]
    assert sent == [0.0, 1.0, 2.0]
    times = []
    for k in range(250, 600):
        t = k * 0.01
        if k == 255:
            v.state = ("ALT_HOLD", False)
        if k == 312:
            v.state = ("ALT_HOLD", True)
        if "HEARTBEAT" in s.due(t, t, v):
            times.append(round(t, 2))
    # 2.55 and 3.12: at once, under the 1 Hz wall cap; 3, 4, 5: the schedule as it was
    assert times == [2.55, 3.0, 3.12, 4.0, 5.0]


@pytest.mark.timeout(10)
def test_without_the_vehicle_or_with_no_change_only_the_schedule_sends():
    v = _Vehicle()
    s = StreamScheduler((Stream("HEARTBEAT", 1.0, 1.0, changes_with=lambda v: v.state),))
    assert sum("HEARTBEAT" in s.due(k * 0.01, k * 0.01, v) for k in range(500)) == 5
    v.state = ("SURFACE", True)
    assert sum("HEARTBEAT" in s.due(k * 0.01, k * 0.01) for k in range(500, 1000)) == 5


@pytest.mark.timeout(10)
def test_a_new_rate_keeps_the_send_on_change_and_a_stopped_stream_sends_nothing():
    v = _Vehicle()
    s = StreamScheduler((Stream("HEARTBEAT", 1.0, 1.0, changes_with=lambda v: v.state),))
    s.set_rate("HEARTBEAT", 0.5)
    sent = []
    for k in range(400):
        t = k * 0.01
        if k == 150:
            v.state = ("ALT_HOLD", False)
        if "HEARTBEAT" in s.due(t, t, v):
            sent.append(round(t, 2))
    assert sent == [0.0, 1.5, 2.0]  # 0.5 Hz, and the mode change at once
    s.set_rate("HEARTBEAT", 0)
    v.state = ("SURFACE", True)
    assert not any("HEARTBEAT" in s.due(k * 0.01, k * 0.01, v) for k in range(400, 800))
