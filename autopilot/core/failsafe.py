"""Failsafes in the manner of ArduSub: a lost navigation fix, a lost ground station.

Pure: ``check(now, ...)`` with wall-clock seconds returns what tripped or cleared. Both are
judged on the wall clock: a fix that stops arriving is lost however simulation time runs.

- Navigation: no fix for FS_NAV_TIMEOUT -> thrust to zero and a STATUSTEXT. The failsafe is
  latched: when the fix comes back the vehicle does not fly on by itself; a mode change or a
  new arming clears it (explicit recovery).
- Ground station: no GCS heartbeat for FS_GCS_TIMEOUT while armed, once one was heard ->
  FS_GCS_ENABLE: 0 off, 1 warn, 2 disarm, 3 hold (POSHOLD), 4 surface (SURFACE).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum


class GcsAction(IntEnum):
    OFF = 0
    WARN = 1
    DISARM = 2
    HOLD = 3
    SURFACE = 4


@dataclass(frozen=True)
class FailsafeEvent:
    """A change of failsafe state, for the commander to act on and announce."""

    kind: str
    tripped: bool
    text: str


class Failsafes:
    """The failsafe timers and latches."""

    def __init__(self, nav_timeout: float, gcs_timeout: float, gcs_action: int) -> None:
        self.nav_timeout = nav_timeout
        self.gcs_timeout = gcs_timeout
        self.gcs_action = GcsAction(gcs_action)
        self.last_fix = -math.inf
        self.last_gcs = -math.inf
        self.nav_lost = False
        self.nav_latched = False
        self.gcs_lost = False

    def fix_received(self, now: float) -> None:
        self.last_fix = now

    def gcs_heard(self, now: float) -> None:
        self.last_gcs = now

    @property
    def fix_fresh(self) -> bool:
        return not self.nav_lost and math.isfinite(self.last_fix)

    def clear_latch(self) -> None:
        """An explicit recovery (mode change, arming) once the fix is back."""
        if not self.nav_lost:
            self.nav_latched = False

    @property
    def state(self) -> str:
        parts = [n for n, on in (("nav", self.nav_latched), ("gcs", self.gcs_lost)) if on]
        return "+".join(parts) if parts else "none"

    def check(self, now: float, armed: bool, fix_age: float | None = None) -> list[FailsafeEvent]:
        """Trip or clear on the clocks: ``fix_age`` (default ``now - last fix``) is how old the
        navigation fix is, in whatever time the caller judges it (simulation time in lockstep)."""
        events = []
        age = now - self.last_fix if fix_age is None else fix_age
        nav_lost = age > self.nav_timeout
        if nav_lost and not self.nav_lost and math.isfinite(self.last_fix):
            self.nav_lost = self.nav_latched = True
            events.append(FailsafeEvent("nav", True, "Failsafe: navigation fix lost"))
        elif not nav_lost and self.nav_lost:
            self.nav_lost = False
            events.append(FailsafeEvent("nav", False, "Navigation fix back: change mode to resume"))
        gcs_lost = math.isfinite(self.last_gcs) and now - self.last_gcs > self.gcs_timeout
        if gcs_lost and not self.gcs_lost and armed and self.gcs_action is not GcsAction.OFF:
            self.gcs_lost = True
            events.append(
                FailsafeEvent("gcs", True, f"Failsafe: GCS lost, action {self.gcs_action.name}")
            )
        elif not gcs_lost and self.gcs_lost:
            self.gcs_lost = False
            events.append(FailsafeEvent("gcs", False, "GCS link back"))
        return events
