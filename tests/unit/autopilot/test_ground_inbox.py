"""The ground link's budget on a fake clock: how much a turn reads and handles, what waits
for later turns and what stays unread, all counted in fake time."""

from __future__ import annotations

import pytest

from autopilot.ground_inbox import DATAGRAMS_PER_TURN, GroundInbox
from tests.support.fake_clock import FakeClock

PERIOD = 0.01


class Link:
    """A link's datagrams of ``sizes`` messages each, numbered in order; then nothing."""

    def __init__(self, *sizes: int) -> None:
        self.queue, n = [], 0
        for size in sizes:
            self.queue.append(list(range(n, n + size)))
            n += size
        self.parsed = 0

    def read(self) -> list[int] | None:
        if not self.queue:
            return None
        self.parsed += 1
        return self.queue.pop(0)

    def fill(self, inbox: GroundInbox, read=None) -> None:
        inbox.fill(read or self.read)


def handle_all(inbox: GroundInbox, clock: FakeClock, cost: float) -> list[int]:
    handled = []
    for msg in inbox.due():
        handled.append(msg)
        clock.t += cost
    return handled


def test_a_turn_handles_a_period_s_share_and_the_rest_waits_in_order():
    clock = FakeClock()
    inbox = GroundInbox(PERIOD, share=0.25, clock=clock.now)
    Link(10, 10).fill(inbox)
    first = handle_all(inbox, clock, cost=0.0005)  # 2.5 ms of budget: 5 messages
    assert first == list(range(5))
    assert inbox.deferred == 15 and len(inbox) == 15
    # the 2.5 ms those took earned a quarter of that: one message, and a second overdraws
    assert handle_all(inbox, clock, cost=0.0005) == [5, 6]
    clock.t += 2 * PERIOD  # 5 ms of share, capped at one period's 2.5 ms
    assert handle_all(inbox, clock, cost=0.0005) == list(range(7, 12))
    assert inbox.deferred == 15  # a message waiting again is counted once
    clock.t += 10.0
    assert handle_all(inbox, clock, cost=0.0) == list(range(12, 20))
    assert len(inbox) == 0 and inbox.handle_in() is None


def test_a_quiet_link_is_handled_in_the_turn_its_messages_come():
    clock = FakeClock()
    inbox = GroundInbox(PERIOD, share=0.25, clock=clock.now)
    for turn in range(100):
        Link(1).fill(inbox)
        assert handle_all(inbox, clock, cost=0.0002) == [0], turn
        clock.t += PERIOD
    assert inbox.deferred == 0


def test_while_the_backlog_is_full_the_link_is_not_read():
    """64 KB datagrams of 2600 requests each into a backlog of 1000: the first is kept whole,
    the others stay unread (in the socket's buffer) until the backlog has room again."""
    clock = FakeClock()
    inbox = GroundInbox(PERIOD, share=0.25, backlog=1000, clock=clock.now)
    link = Link(*[2600] * 5)
    link.fill(inbox)
    assert len(inbox) == 2600 and link.parsed == 1 and not inbox.has_room
    handled = handle_all(inbox, clock, cost=0.001)
    assert handled == [0, 1, 2]  # 2.5 ms: the third overdraws, the fourth waits
    assert inbox.deferred == 2597
    # the 3 ms those took earned 0.75 ms: one more message, then 0.5 ms to earn back
    assert handle_all(inbox, clock, cost=0.001) == [3]
    assert inbox.handle_in() == pytest.approx(0.0005 / 0.25)
    link.fill(inbox)
    assert link.parsed == 1  # still full: nothing read
    clock.t += 0.002
    assert inbox.handle_in() == 0.0


def test_a_turn_reads_a_bounded_number_of_datagrams_and_stops_once_reading_took_its_share():
    clock = FakeClock()
    inbox = GroundInbox(PERIOD, share=0.25, clock=clock.now)
    link = Link(*[1] * 100)
    link.fill(inbox)
    assert len(inbox) == DATAGRAMS_PER_TURN

    def slow_read():
        clock.t += 0.002  # parsing a big datagram
        return link.read()

    inbox = GroundInbox(PERIOD, share=0.25, clock=clock.now)
    link.fill(inbox, slow_read)
    assert len(inbox) == 2  # 4 ms of reading is past the 2.5 ms of a turn


def test_datagrams_without_a_valid_message_do_not_end_the_turns_reading():
    """Junk (a datagram whose parse gives nothing) is read and passed over in the same turn,
    up to DATAGRAMS_PER_TURN; only an empty socket ends the reading."""
    clock = FakeClock()
    inbox = GroundInbox(PERIOD, clock=clock.now)
    link = Link(0, 0, 0, 2, 0, 1)
    link.fill(inbox)
    assert link.parsed == 6 and len(inbox) == 3
