"""A wall clock that moves only when a test moves it: what the scheduler and the ground
link's budget are tested on, counting fake time."""

from __future__ import annotations


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t

    def spin_until(self, deadline: float) -> None:
        self.t = max(self.t, deadline)
