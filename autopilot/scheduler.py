"""When the control loops run: on the wall clock, or on simulation time.

Real time: the loops run at ``--rate`` on the wall clock with absolute deadlines (sleep until
1 ms before, then spin: ``time.sleep`` oversleeps ~0.1 ms), on the latest fix. A tick more
than a period late is not made up: the deadlines skip to the next one still ahead, on the
same grid.

Simulation clock (the simulator's HEARTBEAT says its time is not the wall's: lockstep, or a
speedup other than 1): the samples drive the loop. Every sample is answered at once; a control
tick runs when simulation time reaches the next sample instant, so ``--rate`` is a rate of the
vehicle's time at any speedup. In lockstep the autopilot polls for the simulator's next sample
while the simulator is talking (waking a sleeping process costs ~35 us a datagram here, ten
times the whole raw exchange) and sleeps while it is silent.

Between turns, the ground link and the failsafes are looked at every ``GCS_POLL`` of wall time.

The scheduler knows what it runs only through ``Scheduled`` (as PX4's ``ScheduledWorkItem``
knows only ``Run()``): its links' readiness, the simulator's samples, the tick, the answer and
the housekeeping; and its time only through a ``Clock``, so a test can run it on a fake one.
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

from auvlink.mavlink.simlink import LOCKSTEP_SPIN

SPIN_MARGIN = 0.001
"""Sleep until this long before a deadline, then spin (time.sleep oversleeps ~0.1 ms)."""
GCS_POLL = 0.002
GCS_QUIET_SHARE = 0.25
"""In real time, the ground link is not served in this share of a period before a deadline:
serving it there (reading and handling take up to two shares of autopilot/ground_inbox.py's
budget) would start the tick late; it waits until just after the tick."""
"""On the simulation clock, how often the ground link and the failsafes are looked at."""
LOCKSTEP_WAIT = 0.005
"""Longest wait for a lockstep sample, so the slice still looks at its deadline."""
SIM_SILENT = 0.05
"""Seconds without a sample after which a lockstep autopilot stops polling for the next."""
TICK_EARLY_S = 1e-9
"""A sample this close before the next tick instant is on it (float stamps)."""
SIM_CLOCK_RESET_TICKS = 10
"""A sample more than this many periods before the next tick instant means the simulator's
clock went back (a restarted simulator): tick at once and schedule from it."""


class Timebase(enum.Enum):
    """What paces the loop, as the simulator's HEARTBEAT says."""

    WALL = "wall"
    """Real time: the wall clock's deadlines."""
    SIM = "sim"
    """The simulator's clock, not the wall's (a speedup): the samples, as they come."""
    LOCKSTEP = "lockstep"
    """The simulator waits for each answer: the samples, polled for while it talks."""


@dataclass(frozen=True, slots=True)
class Ready:
    """Which links have something to read."""

    sim: bool = False
    gcs: bool = False


class Scheduled(Protocol):
    """What the scheduler runs: one vehicle's links and turns."""

    def timebase(self) -> Timebase:
        """What paces the loop now."""
        ...

    def wait(self, timeout: float, gcs: bool = True) -> Ready:
        """Wait up to ``timeout`` seconds for either link to have something to read (the
        simulator's alone when not ``gcs``)."""
        ...

    def receive(self, timeout: float = 0.0, spin: float = 0.0) -> Iterable[float]:
        """The simulator's new samples, taken one at a time as they are iterated: the
        simulation time of each. Waits up to ``timeout`` for the first (polling for ``spin``
        of it); a sample is taken only when the one before it has been answered."""
        ...

    def tick(self, t: float, scheduled: float) -> None:
        """One control step on the newest sample (simulation time ``t``), due at wall time
        ``scheduled``."""
        ...

    def publish(self) -> None:
        """Answer the newest sample, then publish the tick's records."""
        ...

    def serve_gcs(self, now: float) -> None:
        """Take what the ground stations sent (within the turn's budget)."""
        ...

    def housekeeping(self, now: float) -> None:
        """The failsafes, the telemetry, the timers between turns."""
        ...


class Clock(Protocol):
    """The wall clock the scheduler reads and spins on."""

    def now(self) -> float: ...

    def spin_until(self, deadline: float) -> None: ...


class Stoppable(Protocol):
    def check(self) -> None:
        """Raise to end the run (auvlink.cli.StopSignal: on SIGINT or SIGTERM)."""
        ...


class MonotonicClock:
    """``time.monotonic``; spinning polls it."""

    now = staticmethod(time.monotonic)

    @staticmethod
    def spin_until(deadline: float) -> None:
        while time.monotonic() < deadline:
            pass


class Scheduler:
    """Runs the ticks, answers and housekeeping of a ``Scheduled`` until a stop."""

    def __init__(self, vehicle: Scheduled, period: float, clock: Clock | None = None) -> None:
        self.vehicle = vehicle
        self.period = period
        self.clock = clock or MonotonicClock()
        self._next_sim_tick = 0.0
        self._sim_t = 0.0
        """Simulation time of the newest sample (real time ticks on it)."""
        self._heard = -math.inf
        """Wall-clock time the simulator last sent a sample."""

    def run(self, stop: Stoppable) -> None:
        v, clock = self.vehicle, self.clock
        next_tick = clock.now()
        while True:
            stop.check()
            now = clock.now()
            timebase = v.timebase()
            if timebase is Timebase.LOCKSTEP:
                self._lockstep_slice(now + GCS_POLL)
            elif timebase is Timebase.SIM:  # the samples tick the loop (_take), as they come
                self._wait(now + GCS_POLL)
            else:
                if now >= next_tick:
                    v.tick(self._sim_t, scheduled=next_tick)
                    v.publish()
                    next_tick += self.period
                    if now - next_tick > self.period:
                        next_tick += self.period * math.ceil((now - next_tick) / self.period)
                self._wait(next_tick, quiet=GCS_QUIET_SHARE * self.period)
            v.housekeeping(clock.now())

    def _take(self, samples: Iterable[float]) -> None:
        """Samples from the simulator; on the simulation clock each one ticks and is answered."""
        v, clock = self.vehicle, self.clock
        for t in samples:
            self._sim_t = t
            self._heard = clock.now()
            if v.timebase() is Timebase.WALL:
                continue
            due = self._next_sim_tick
            if t >= due - TICK_EARLY_S or t < due - SIM_CLOCK_RESET_TICKS * self.period:
                v.tick(t, scheduled=clock.now())
                self._next_sim_tick = t + self.period
            v.publish()

    def _lockstep_slice(self, deadline: float) -> None:
        """Answer the simulator until ``deadline``, polling for its next sample while it is
        talking (a silent simulator, e.g. a dead one, is waited for asleep)."""
        v, clock = self.vehicle, self.clock
        while v.timebase() is Timebase.LOCKSTEP:
            now = clock.now()
            spin = LOCKSTEP_SPIN if now - self._heard < SIM_SILENT else 0.0
            self._take(v.receive(timeout=LOCKSTEP_WAIT, spin=spin))
            if clock.now() >= deadline:
                break
        v.serve_gcs(clock.now())

    def _wait(self, deadline: float, quiet: float = 0.0) -> None:
        """Serve the links until ``deadline``, the ground link not in the last ``quiet``
        seconds; in real time spin the last millisecond."""
        v, clock = self.vehicle, self.clock
        while True:
            remaining = deadline - clock.now()
            if remaining <= 0:
                return
            gcs = remaining > quiet
            until = quiet if gcs and quiet > SPIN_MARGIN else SPIN_MARGIN
            ready = v.wait(max(0.0, remaining - until), gcs=gcs)
            if ready.sim:
                self._take(v.receive())
            if ready.gcs:
                v.serve_gcs(clock.now())
            if not (ready.sim or ready.gcs) and remaining <= SPIN_MARGIN:
                clock.spin_until(deadline)
                return
