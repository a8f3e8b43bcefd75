"""The ground link's share of the loop: ground-station traffic taken a bounded amount a turn.

A ground station can send far more valid requests than the vehicle can answer: 20 datagrams
of 64 KB packed with PARAM_REQUEST_READ are 52,000 requests, seconds of work that, done in one
turn, stall the control loop long enough to trip the navigation failsafe; a PARAM_SET flood
of 5000/s is more work a second than a second has. As ArduPilot's GCS_MAVLINK and PX4's
MAVLink receiver take a bounded amount of a link per loop (and a serial port's buffer
overflows beyond it), the control tick and the simulator link come first here: per turn the
ground link reads at most ``DATAGRAMS_PER_TURN`` datagrams (stopping early once reading took a
period's share), and handles messages, answers included, for at most ``SHARE`` of the wall
time that passed (at most one control period's share at once). What is left waits for later
turns in a backlog (deferred, counted); while ``BACKLOG`` messages wait, the link is not read
at all, so its socket's buffer fills and the system drops what comes beyond it (the shell
counts those drops from the system's counter). Reading a datagram only to drop it would cost
the loop as much as the flood it is meant to shed.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

SHARE = 0.1
"""The share of the wall time the ground link's messages may take."""
DATAGRAMS_PER_TURN = 16
"""Datagrams read from the ground link in one turn, at most."""
BACKLOG = 1024
"""Messages waiting for later turns beyond which the link is not read (a datagram read is
kept whole, so one more datagram's worth at most): a mission upload or a parameter fetch is
far less, a flood far more."""

Message = TypeVar("Message")


class GroundInbox(Generic[Message]):
    """The ground link's messages, read and handled within the turn's budget."""

    def __init__(
        self,
        period: float,
        *,
        share: float = SHARE,
        backlog: int = BACKLOG,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.share = share
        self.turn_budget = share * period
        """Seconds of handling one turn may take at most (a control period's share)."""
        self.limit = backlog
        self.clock = clock
        self.deferred = 0
        """Messages that waited for a later turn."""
        self._backlog: deque[Message] = deque()
        self._counted = 0
        """Messages at the front of the backlog already counted as deferred."""
        self._allowance = self.turn_budget
        self._refilled = clock()

    def __len__(self) -> int:
        return len(self._backlog)

    @property
    def has_room(self) -> bool:
        """Whether the link may be read (fewer than ``BACKLOG`` messages wait)."""
        return len(self._backlog) < self.limit

    def handle_in(self) -> float | None:
        """Seconds until waiting messages may be handled (0: now), None when none waits."""
        if not self._backlog:
            return None
        return max(0.0, -self._refill() / self.share)

    def fill(self, read: Callable[[], list[Message] | None]) -> None:
        """Read datagrams into the backlog while it has room: ``read`` gives one datagram's
        messages (empty for a datagram without a valid one, so junk does not end the turn's
        reading; None when none is left); at most ``DATAGRAMS_PER_TURN``, and none after
        the turn's share of reading is spent."""
        start = self.clock()
        for _ in range(DATAGRAMS_PER_TURN):
            if not self.has_room:
                return
            msgs = read()
            if msgs is None:
                return
            self._backlog.extend(msgs)
            if self.clock() - start > self.turn_budget:
                return

    def due(self) -> Iterator[Message]:
        """The messages to handle this turn, oldest first, each handled (and answered) by
        the caller before the next is given: the time that takes is charged to the budget.
        Those left wait for a later turn."""
        self._refill()
        backlog = self._backlog
        while backlog and self._allowance > 0.0:
            msg = backlog.popleft()
            self._counted = max(0, self._counted - 1)
            started = self.clock()
            yield msg
            self._allowance -= self.clock() - started
        self.deferred += len(backlog) - self._counted
        self._counted = len(backlog)

    def _refill(self) -> float:
        """The allowance now: the share of the time since the last refill, capped."""
        now = self.clock()
        self._allowance = min(
            self.turn_budget, self._allowance + (now - self._refilled) * self.share
        )
        self._refilled = now
        return self._allowance
