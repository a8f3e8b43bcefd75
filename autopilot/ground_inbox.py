"""The ground link's share of the loop: ground-station traffic taken a bounded amount a turn.

A ground station can send far more valid requests than the vehicle can answer: 20 datagrams
of 64 KB packed with PARAM_REQUEST_READ are 52,000 requests, seconds of work that, done in one
turn, stall the control loop long enough to trip the navigation failsafe; a PARAM_SET flood
of 5000/s is more work a second than a second has. As ArduPilot's GCS_MAVLINK and PX4's
MAVLink receiver take a bounded amount of a link per loop, the control tick and the simulator
link come first here: per turn the ground link reads at most ``DATAGRAMS_PER_TURN`` datagrams
(stopping early once reading took a period's share), and handles messages, answers included,
for at most ``SHARE`` of the wall time that passed (at most one control period's share at
once). What is left waits for later turns in a backlog of at most ``BACKLOG`` messages
(deferred); beyond the backlog it is dropped. Both are counted.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterator
from typing import Generic, TypeVar

SHARE = 0.25
"""The share of the wall time the ground link's messages may take."""
DATAGRAMS_PER_TURN = 16
"""Datagrams read from the ground link in one turn, at most."""
BACKLOG = 1024
"""Messages kept for later turns, at most: a mission upload or a parameter fetch is far
less, a flood far more."""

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
        self.dropped = 0
        """Messages dropped because the backlog was full."""
        self._backlog: deque[Message] = deque()
        self._counted = 0
        """Messages at the front of the backlog already counted as deferred."""
        self._allowance = self.turn_budget
        self._refilled = clock()

    def __len__(self) -> int:
        return len(self._backlog)

    def fill(self, read: Callable[[], list[Message]]) -> None:
        """Read datagrams (``read`` gives one datagram's messages, empty when none is left)
        into the backlog: at most ``DATAGRAMS_PER_TURN``, and none after the turn's budget of
        reading is spent; messages beyond the backlog's limit are dropped."""
        start = self.clock()
        for _ in range(DATAGRAMS_PER_TURN):
            msgs = read()
            if not msgs:
                return
            room = max(0, self.limit - len(self._backlog))
            self._backlog.extend(msgs[:room])
            self.dropped += max(0, len(msgs) - room)
            if self.clock() - start > self.turn_budget:
                return

    def due(self) -> Iterator[Message]:
        """The messages to handle this turn, oldest first, each handled (and answered) by
        the caller before the next is given: the time that takes is charged to the budget.
        Those left wait for a later turn."""
        now = self.clock()
        self._allowance = min(
            self.turn_budget, self._allowance + (now - self._refilled) * self.share
        )
        self._refilled = now
        backlog = self._backlog
        while backlog and self._allowance > 0.0:
            msg = backlog.popleft()
            self._counted = max(0, self._counted - 1)
            started = self.clock()
            yield msg
            self._allowance -= self.clock() - started
        self.deferred += len(backlog) - self._counted
        self._counted = len(backlog)
