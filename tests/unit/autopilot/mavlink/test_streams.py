"""Telemetry streams: rates in simulation time, caps in wall time, and rates a ground station
sets (SET_MESSAGE_INTERVAL)."""

from __future__ import annotations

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
