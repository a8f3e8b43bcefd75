"""When the control loops run: on the wall clock, or on simulation time.

Real time: the loops run at ``--rate`` on the wall clock with absolute deadlines (sleep until
1 ms before, then spin: ``time.sleep`` oversleeps ~0.1 ms), on the latest fix.

Simulation clock (the simulator's HEARTBEAT says its time is not the wall's: lockstep, or a
speedup other than 1): the samples drive the loop. Every sample is answered at once; a control
tick runs when simulation time reaches the next sample instant, so ``--rate`` is a rate of the
vehicle's time at any speedup. In lockstep the autopilot polls for the simulator's next sample
while the simulator is talking (waking a sleeping process costs ~35 us a datagram here, ten
times the whole raw exchange) and sleeps while it is silent.

Between turns, the ground link and the failsafes are looked at every ``GCS_POLL`` of wall time.
"""

from __future__ import annotations

import math
import select
import time
from typing import TYPE_CHECKING

from auvlink.cli import StopSignal
from auvlink.mavlink.simlink import LOCKSTEP_SPIN

if TYPE_CHECKING:
    from autopilot.process import AutopilotProcess

SPIN_MARGIN = 0.001
"""Sleep until this long before a deadline, then spin (time.sleep oversleeps ~0.1 ms)."""
GCS_POLL = 0.002
"""On the simulation clock, how often the ground link and the failsafes are looked at."""
SIM_SILENT = 0.05
"""Seconds without a sample after which a lockstep autopilot stops polling for the next."""
TICK_EARLY_S = 1e-9
"""A sample this close before the next tick instant is on it (float stamps)."""
SIM_CLOCK_RESET_TICKS = 10
"""A sample more than this many periods before the next tick instant means the simulator's
clock went back (a restarted simulator): tick at once and schedule from it."""


class Scheduler:
    """Runs the process's ticks, answers and housekeeping until a stop signal."""

    def __init__(self, process: AutopilotProcess, period: float) -> None:
        self.p = process
        self.period = period
        self._next_sim_tick = 0.0

    def run(self, stop: StopSignal) -> None:
        p, sim = self.p, self.p.sim
        next_tick = time.monotonic()
        while True:
            stop.check()
            now = time.monotonic()
            if sim.lockstep:
                self._lockstep_slice(now + GCS_POLL)
            elif sim.sim_clock:  # the samples tick the loop (_take), as they come
                self._wait(now + GCS_POLL)
            else:
                if now >= next_tick:
                    p.tick(sim.sim_t, scheduled=next_tick)
                    p.answer()
                    p.publish()
                    next_tick += self.period
                    if now - next_tick > self.period:
                        next_tick += self.period * math.ceil((now - next_tick) / self.period)
                self._wait(next_tick)
            p.housekeeping(time.monotonic())

    def _take(self, msgs: list) -> None:
        """Samples from the simulator; on the simulation clock each one ticks and is answered."""
        p, sim = self.p, self.p.sim
        for msg in msgs:
            if not sim.take(msg, time.monotonic()) or not sim.sim_clock:
                continue
            t = sim.sim_t
            due = self._next_sim_tick
            if t >= due - TICK_EARLY_S or t < due - SIM_CLOCK_RESET_TICKS * self.period:
                p.tick(t, scheduled=time.monotonic())
                self._next_sim_tick = t + self.period
            p.answer()
            p.publish()

    def _lockstep_slice(self, deadline: float) -> None:
        """Answer the simulator until ``deadline``, polling for its next sample while it is
        talking (a silent simulator, e.g. a dead one, is waited for asleep)."""
        sim = self.p.sim
        while sim.lockstep:
            now = time.monotonic()
            spin = LOCKSTEP_SPIN if now - sim.last_wall < SIM_SILENT else 0.0
            self._take(sim.endpoint.wait_recv(spin=spin))
            if time.monotonic() >= deadline:
                break
        self.p.serve_gcs(time.monotonic())

    def _wait(self, deadline: float) -> None:
        """Serve the links until ``deadline``; in real time spin the last millisecond."""
        sim_sock, gcs_sock = self.p.sim.endpoint.sock, self.p.gcs.sock
        socks = [sim_sock, gcs_sock]
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            ready, _, _ = select.select(socks, [], [], max(0.0, remaining - SPIN_MARGIN))
            if sim_sock in ready:
                self._take(self.p.sim.endpoint.recv())
            if gcs_sock in ready:
                self.p.serve_gcs(time.monotonic())
            if not ready and remaining <= SPIN_MARGIN:
                while time.monotonic() < deadline:
                    pass
                return
