"""Telemetry streams to the ground station: which message is due, at what rate.

Rates are in simulation time and capped in wall-clock time: at 100x in lockstep a 10 Hz
stream would otherwise be 1000 messages a second, and MAVProxy, flooded, silently stops
answering mission requests. Each message's default stream is declared beside its builder
(``autopilot/mavlink/telemetry/``).

A stream may also name the state its message reports that a ground station must hear at once
(``changes_with``): when that state changes, the message goes out at the next ``due`` between
the periodic ones, whose schedule it leaves as it was. ArduPilot does so for the HEARTBEAT
(``gcs().send_message(MSG_HEARTBEAT)`` on a mode change queues one message, apart from the
stream), and QGroundControl's Start Mission waits for the armed HEARTBEAT.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable
from dataclasses import dataclass, replace
from typing import Any

WALL_CAP_HZ = 20.0
"""Most messages a second of one stream, whatever the speedup (tens of Hz)."""


@dataclass(frozen=True)
class Stream:
    """A periodic message: its rate in simulation time, its cap in wall-clock time (Hz)."""

    name: str
    rate: float
    wall_cap: float = WALL_CAP_HZ
    changes_with: Callable[[Any], Hashable] | None = None
    """The state whose change sends the message at once, read from the vehicle (the
    ``Onboard`` its builder reads); None: on its schedule only."""


class StreamScheduler:
    """Decides which streams are due at (simulation time, wall time).

    A stream is due once its period has passed in simulation time, or in wall-clock time
    (simulation time stops when the simulator does, and that is when a ground station most
    needs to hear the vehicle), and never faster than its wall-clock cap.
    """

    def __init__(self, streams: tuple[Stream, ...]) -> None:
        self.defaults = {s.name: s for s in streams}
        self.streams = streams
        self._next_sim = {s.name: -math.inf for s in streams}
        self._next_nominal = {s.name: -math.inf for s in streams}
        self._next_cap = {s.name: -math.inf for s in streams}
        self._watched = _watched(streams)
        self._reported: dict[str, Hashable] = {}
        """The state each watched message last reported."""

    def set_rate(self, name: str, rate: float | None) -> None:
        """Stream ``name`` at ``rate`` Hz of simulation time, 0 to stop it, None for its
        default (SET_MESSAGE_INTERVAL, REQUEST_DATA_STREAM). The wall-clock cap stays: a
        ground station asking for 200 Hz at 100x still gets tens of messages a second. A rate
        that is not a number, or negative, is a ValueError and changes nothing."""
        if rate is not None and not (math.isfinite(rate) and rate >= 0.0):
            raise ValueError(f"stream rate {rate!r} Hz is not a rate")
        kept = [s for s in self.streams if s.name != name]
        default = self.defaults.get(name)
        if rate is None:
            chosen = default
        elif rate > 0:
            chosen = replace(default, rate=rate) if default else Stream(name, rate)
        else:
            chosen = None
        self.streams = tuple(kept + ([chosen] if chosen is not None else []))
        self._watched = _watched(self.streams)
        for table in (self._next_sim, self._next_nominal, self._next_cap):
            table.setdefault(name, -math.inf)

    def interval_us(self, name: str) -> int:
        """MESSAGE_INTERVAL's figure for ``name``: the interval in force in microseconds (a
        rate above the wall-clock cap runs at the cap), -1 when not streamed."""
        stream = next((s for s in self.streams if s.name == name), None)
        if stream is None:
            return -1
        return round(1e6 / min(stream.rate, stream.wall_cap))

    def due(self, sim_t: float, wall: float, onboard: Any = None) -> list[str]:
        """The messages to send now: those whose period has passed, and (given the vehicle)
        those whose watched state changed since they were last due, whatever their rate."""
        names = []
        for s in self.streams:
            n = s.name
            if wall < self._next_cap[n]:
                continue
            if sim_t >= self._next_sim[n] or wall >= self._next_nominal[n]:
                names.append(n)
                self._next_sim[n] = sim_t + 1.0 / s.rate
                self._next_nominal[n] = wall + 1.0 / s.rate
                self._next_cap[n] = wall + 1.0 / s.wall_cap
        if onboard is not None:
            for n, state_of in self._watched.items():
                state = state_of(onboard)
                if n not in names and state != self._reported.get(n, state):
                    names.append(n)
                self._reported[n] = state
        return names


def _watched(streams: tuple[Stream, ...]) -> dict[str, Callable[[Any], Hashable]]:
    """The state each running stream sends its message on at once, by name."""
    return {s.name: s.changes_with for s in streams if s.changes_with is not None}
