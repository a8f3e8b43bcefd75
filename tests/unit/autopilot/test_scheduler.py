"""The scheduler on a fake clock: what it runs and when, counted in fake time.

The vehicle here is a stand-in for the autopilot process behind the scheduler's protocol
(``Scheduled``): its simulator sends samples at given wall times (in lockstep, a fixed time
after each answer, as the real one does), its ground station at others, and each tick can
cost wall time. Nothing sleeps: waiting moves the fake clock to the next arrival.
"""

from __future__ import annotations

import math

import pytest

from autopilot.scheduler import (
    GCS_POLL,
    SIM_CLOCK_RESET_TICKS,
    SIM_SILENT,
    Ready,
    Scheduler,
    Timebase,
)
from auvlink.cli import Stop
from auvlink.mavlink.simlink import LOCKSTEP_SPIN
from tests.support.fake_clock import FakeClock

PERIOD = 0.01


class StopAt:
    """Ends the run once the fake clock reaches ``end``."""

    def __init__(self, clock: FakeClock, end: float) -> None:
        self.clock, self.end = clock, end

    def check(self) -> None:
        if self.clock.t >= self.end:
            raise Stop("SIGTERM")


class FakeVehicle:
    """A vehicle behind the scheduler's protocol, on a fake clock.

    ``samples``: (wall time of arrival, simulation time) of the simulator's samples; with
    ``lockstep_turn`` the simulator instead sends its next sample (``sim_step`` later in its
    time) that long after each answer, ``lockstep_samples`` of them. ``gcs``: wall times
    datagrams from a ground station arrive. ``tick_cost``: the wall time of a tick, by its
    number.
    """

    def __init__(
        self,
        clock: FakeClock,
        timebase: Timebase,
        samples: list[tuple[float, float]] = (),
        gcs: list[float] = (),
        tick_cost=lambda n: 0.0,
        gcs_cost: float = 0.0,
        lockstep_turn: float | None = None,
        sim_step: float = 0.002,
        lockstep_samples: int = 0,
    ) -> None:
        self.clock = clock
        self.base = timebase
        self.samples = sorted(samples)
        self.gcs = sorted(gcs)
        self.tick_cost = tick_cost
        self.gcs_cost = gcs_cost
        self.lockstep_turn = lockstep_turn
        self.sim_step = sim_step
        self.lockstep_left = lockstep_samples
        self.newest: float | None = None
        self.ticks: list[tuple[float, float, float]] = []
        """(simulation time, scheduled, started) of each tick."""
        self.answers: list[float] = []
        self.served: list[float] = []
        self.spins: list[tuple[float, float]] = []
        """(wall time, spin) of each wait for a lockstep sample."""
        self.housekeeping_calls = 0

    def timebase(self) -> Timebase:
        return self.base

    def _next_arrival(self, gcs: bool = True) -> float:
        return min([math.inf] + [w for w, _ in self.samples[:1]] + (self.gcs[:1] if gcs else []))

    def wait(self, timeout: float, gcs: bool = True) -> Ready:
        now = self.clock.t
        if self._ready(gcs) != Ready():
            return self._ready(gcs)
        until = min(now + timeout, self._next_arrival(gcs))
        if timeout > 0.0 and until <= now:  # a wait shorter than the clock's resolution
            until = math.nextafter(now, math.inf)
        self.clock.t = max(now, until)
        return self._ready(gcs)

    def _ready(self, gcs: bool = True) -> Ready:
        t = self.clock.t
        return Ready(
            bool(self.samples) and self.samples[0][0] <= t,
            gcs and bool(self.gcs) and self.gcs[0] <= t,
        )

    def receive(self, timeout: float = 0.0, spin: float = 0.0):
        if self.lockstep_turn is not None:
            self.spins.append((self.clock.t, spin))
        if timeout > 0.0 and not self._ready().sim:
            self.wait(timeout)
        while self.samples and self.samples[0][0] <= self.clock.t:
            _, t = self.samples.pop(0)
            self.newest = t
            yield t

    def tick(self, t: float, scheduled: float) -> None:
        self.ticks.append((t, scheduled, self.clock.t))
        self.clock.t += self.tick_cost(len(self.ticks) - 1)

    def publish(self) -> None:
        if self.base is Timebase.WALL:
            return
        self.answers.append(self.newest)
        if self.lockstep_turn is not None and self.lockstep_left > 0:
            self.lockstep_left -= 1
            self.samples.append((self.clock.t + self.lockstep_turn, self.newest + self.sim_step))

    def serve_gcs(self, now: float) -> None:
        self.served.append(now)
        while self.gcs and self.gcs[0] <= now:
            self.gcs.pop(0)
        self.clock.t += self.gcs_cost

    def housekeeping(self, now: float) -> None:
        self.housekeeping_calls += 1


def run(vehicle: FakeVehicle, seconds: float) -> None:
    with pytest.raises(Stop):
        Scheduler(vehicle, PERIOD, vehicle.clock).run(StopAt(vehicle.clock, seconds))


def on_grid(times: list[float]) -> list[int]:
    """Each time as a whole number of periods (asserting it is one)."""
    steps = [t / PERIOD for t in times]
    assert steps == pytest.approx([round(s) for s in steps], abs=1e-6)
    return [round(s) for s in steps]


def test_real_time_ticks_start_on_absolute_deadlines_whatever_a_tick_costs():
    clock = FakeClock()
    v = FakeVehicle(clock, Timebase.WALL, tick_cost=lambda n: 0.003 + 0.0005 * (n % 3))
    run(v, 1.0)
    scheduled = [s for _, s, _ in v.ticks]
    assert on_grid(scheduled) == list(range(100))  # no drift from the cost of each tick
    assert [started for _, _, started in v.ticks] == pytest.approx(scheduled, abs=1e-9)


def test_a_tick_less_than_a_period_late_runs_at_once_then_the_grid_goes_on():
    clock = FakeClock()
    v = FakeVehicle(clock, Timebase.WALL, tick_cost=lambda n: 0.015 if n == 10 else 0.001)
    run(v, 0.3)
    assert on_grid([s for _, s, _ in v.ticks]) == list(range(30))  # nothing skipped
    late = [started - s for _, s, started in v.ticks]
    assert late[11] == pytest.approx(0.005) and max(late[12:]) < 1e-9


def test_a_tick_more_than_a_period_late_is_not_made_up():
    """A 35 ms stall at 100 Hz: the next deadline runs once, late; the two after it are
    skipped, not run in a burst, and the loop goes on on the same grid."""
    clock = FakeClock()
    v = FakeVehicle(clock, Timebase.WALL, tick_cost=lambda n: 0.035 if n == 10 else 0.001)
    run(v, 0.3)
    steps = on_grid([s for _, s, _ in v.ticks])
    assert steps[:12] == list(range(12)) and steps[12:] == list(range(14, 30))
    late = [started - s for _, s, started in v.ticks]
    assert late[11] == pytest.approx(0.025) and max(late[:11] + late[12:]) < 1e-9


def test_real_time_ticks_on_the_newest_sample_and_serves_a_ground_station_as_it_sends():
    clock = FakeClock()
    samples = [(0.004 + 0.01 * k, 100.0 + 0.01 * k) for k in range(20)]
    gcs = [0.0125, 0.0571, 0.1333]
    v = FakeVehicle(clock, Timebase.WALL, samples=samples, gcs=gcs)
    run(v, 0.2)
    assert [t for t, _, _ in v.ticks[1:6]] == pytest.approx([100.0, 100.01, 100.02, 100.03, 100.04])
    assert v.served == pytest.approx(gcs)  # at once, not at the next deadline
    assert v.answers == []  # real time answers on its ticks' own schedule, not per sample


def test_ground_traffic_just_before_a_deadline_waits_for_the_tick_and_never_delays_it():
    """A ground station sending 1 ms before each deadline, each datagram costing 2 ms to
    serve: served at once, every tick would start 1 ms late; the ground link waits instead
    until the tick has run (its quiet share of the period) and no tick is late."""
    clock = FakeClock()
    gcs = [PERIOD * k - 0.001 for k in range(1, 30)]
    v = FakeVehicle(clock, Timebase.WALL, gcs=gcs, gcs_cost=0.002)
    run(v, 0.3)
    late = [started - s for _, s, started in v.ticks]
    assert max(late) < 1e-9 and len(v.ticks) == 30
    starts = [started for _, _, started in v.ticks]
    assert len(v.served) == 29  # every datagram served, each right after the tick
    assert [s - PERIOD * round(s / PERIOD) for s in v.served] == pytest.approx([0.0] * 29, abs=1e-9)
    assert starts[1:] == pytest.approx([PERIOD * k for k in range(1, 30)])


def test_on_the_simulation_clock_every_sample_is_answered_and_ticks_follow_simulation_time():
    """A simulator at twice the wall's speed, 500 samples a second of its time: a tick on
    every fifth sample, one period of simulation time apart."""
    clock = FakeClock()
    samples = [(0.001 * k, 0.002 * k) for k in range(500)]
    v = FakeVehicle(clock, Timebase.SIM, samples=samples)
    run(v, 0.5)
    assert v.answers == pytest.approx([t for _, t in samples[: len(v.answers)]])
    assert len(v.answers) >= 499
    ticks = [t for t, _, _ in v.ticks]
    assert on_grid(ticks) == list(range(len(ticks))) and len(ticks) >= 99
    assert [started for _, _, started in v.ticks] == pytest.approx(
        [PERIOD / 2 * k for k in on_grid(ticks)], abs=1e-9
    )  # each tick runs when its sample arrives
    assert v.served == []  # no ground traffic: nothing to serve
    assert v.housekeeping_calls >= 0.5 / GCS_POLL


def test_lockstep_answers_each_sample_as_it_comes_and_polls_while_the_simulator_talks():
    """The simulator sends its next sample 50 us after each answer, 1000 of them, then falls
    silent: every one is answered, ticks run every period of simulation time, the ground link
    is served every GCS_POLL, and polling stops once the simulator has been silent."""
    clock = FakeClock()
    v = FakeVehicle(
        clock,
        Timebase.LOCKSTEP,
        samples=[(0.0, 0.0)],
        lockstep_turn=50e-6,
        lockstep_samples=999,
    )
    run(v, 0.5)
    assert v.answers == pytest.approx([0.002 * k for k in range(1000)])
    assert on_grid([t for t, _, _ in v.ticks]) == list(range(200))
    gaps = [b - a for a, b in zip(v.served, v.served[1:], strict=False)]
    assert max(gaps) <= GCS_POLL + 0.006  # a slice ends at its deadline or a 5 ms wait
    silent_from = 1000 * 50e-6  # the wall time of the last sample
    talking = [spin for t, spin in v.spins if 0.0 < t < silent_from]  # heard before
    silent = [spin for t, spin in v.spins if t > silent_from + SIM_SILENT + 0.01]
    assert set(talking) == {LOCKSTEP_SPIN} and silent and set(silent) == {0.0}


def test_a_restarted_simulator_clock_ticks_at_once_and_schedules_from_its_new_time():
    clock = FakeClock()
    before = [(0.001 * k, 50.0 + 0.002 * k) for k in range(100)]
    after = [(0.1 + 0.001 * k, 0.002 * k) for k in range(100)]
    v = FakeVehicle(clock, Timebase.SIM, samples=before + after)
    run(v, 0.2)
    ticks = [t for t, _, _ in v.ticks]
    restart = ticks.index(0.0)
    assert ticks[restart - 1] > 50.0 > SIM_CLOCK_RESET_TICKS * PERIOD
    assert on_grid(ticks[restart:]) == list(range(len(ticks) - restart))
