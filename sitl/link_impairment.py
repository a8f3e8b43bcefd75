"""A lossy, late, repeating, shuffling link: the queue the simulator passes its datagrams through.

Real acoustic and tethered links lose, delay, duplicate and reorder messages; the autopilot has
to live with all four. ``LinkImpairment`` does to a stream what its ``LinkSettings`` say, using
only the seeded generator it is given, so a run is repeatable for a seed. It knows no sockets
and no clocks: the caller says what time it is (wall clock or simulation time, its choice) when
it pushes a datagram and when it asks for the ones due.

Per datagram, in this order (three draws whenever any setting is non-zero, so that turning on
duplication does not change which datagrams are lost):
- loss: dropped with probability ``loss``;
- duplication: with probability ``duplicate`` it is delivered twice, back to back;
- reordering: with probability ``reorder`` it is held back and delivered just after the next
  datagram that gets through (a swap of neighbours). A held datagram is released after
  ``REORDER_HOLD_LIMIT`` seconds past its due time if nothing follows it, so a sender that goes
  quiet (a lockstep simulator waiting for its answer) loses nothing to reordering alone;
- delay: everything that gets through is due ``delay`` seconds after it was pushed.
"""

from __future__ import annotations

import heapq
import math
import random
from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")

REORDER_HOLD_LIMIT = 1.0
"""Seconds past its due time after which a datagram held for reordering is released anyway."""


@dataclass(frozen=True)
class LinkSettings:
    """What the link does to each datagram: probabilities in 0..1, delay in seconds."""

    loss: float = 0.0
    delay: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0

    def __post_init__(self) -> None:
        for name in ("loss", "duplicate", "reorder"):
            p = getattr(self, name)
            if not (isinstance(p, int | float) and 0.0 <= p <= 1.0):
                raise ValueError(f"link {name} must be a probability in 0..1, got {p!r}")
        d = self.delay
        if not (isinstance(d, int | float) and math.isfinite(d) and d >= 0.0):
            raise ValueError(f"link delay must be a non-negative number of seconds, got {d!r}")

    @property
    def neutral(self) -> bool:
        """True for a perfect link (every datagram through at once, in order, once)."""
        return not (self.loss or self.delay or self.duplicate or self.reorder)


PERFECT = LinkSettings()


@dataclass
class LinkCounters:
    """What the link did, for the exit report and for tests."""

    pushed: int = 0
    lost: int = 0
    duplicated: int = 0
    reordered: int = 0


class LinkImpairment(Generic[T]):
    """A queue that loses, delays, duplicates and reorders what passes through it."""

    def __init__(self, rng: random.Random, settings: LinkSettings = PERFECT) -> None:
        self._rng = rng
        self.settings = settings
        self.counters = LinkCounters()
        self._queue: list[tuple[float, int, T]] = []
        self._seq = 0
        self._held: tuple[float, list[T]] | None = None

    def __len__(self) -> int:
        """Datagrams waiting (queued or held back)."""
        return len(self._queue) + (len(self._held[1]) if self._held else 0)

    def push(self, datagram: T, now: float) -> None:
        """Hand a datagram to the link at time ``now``."""
        s = self.settings
        self.counters.pushed += 1
        if s.neutral:
            lost = twice = swap = False
        else:
            rng = self._rng
            lost = rng.random() < s.loss
            twice = rng.random() < s.duplicate
            swap = rng.random() < s.reorder
        if lost:
            self.counters.lost += 1
            return
        copies = [datagram, datagram] if twice else [datagram]
        self.counters.duplicated += twice
        due = now + s.delay
        if self._held is not None:
            held_due, held = self._held
            self._held = None
            self._enqueue(due, copies)
            self._enqueue(max(due, held_due), held)
        elif swap:
            self.counters.reordered += 1
            self._held = (due, copies)
        else:
            self._enqueue(due, copies)

    def pass_through(self, datagrams: list[T], now: float) -> list[T]:
        """Push ``datagrams`` at ``now`` and return every datagram due by then.

        A perfect link with nothing in flight hands them straight back: the lockstep hot path
        pays for the impairment only while one is active.
        """
        if self.settings.neutral and not self._queue and self._held is None:
            self.counters.pushed += len(datagrams)
            return datagrams
        for datagram in datagrams:
            self.push(datagram, now)
        return self.pop_due(now)

    def pop_due(self, now: float) -> list[T]:
        """Every datagram due by ``now``, in delivery order."""
        self._release_held_before(now - REORDER_HOLD_LIMIT)
        q = self._queue
        out: list[T] = []
        while q and q[0][0] <= now:
            out.append(heapq.heappop(q)[2])
        return out

    def _release_held_before(self, t: float) -> None:
        if self._held is not None and self._held[0] <= t:
            due, held = self._held
            self._held = None
            self._enqueue(due, held)

    def _enqueue(self, due: float, items: list[T]) -> None:
        for item in items:
            heapq.heappush(self._queue, (due, self._seq, item))
            self._seq += 1
