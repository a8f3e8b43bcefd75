"""Failsafes in the manner of ArduSub: a lost navigation fix, ground station or pilot.

Pure: ``check(now, armed, fix_age)`` returns what tripped or cleared. The ground station's
and the pilot's silences are judged on the wall clock ``now`` (both live in wall time). The
fix's age is the caller's: wall-clock time since the last fix in real time, simulation time
in lockstep and at a speedup (never less than the simulator's wall-clock silence, so a dead
simulator trips it however fast the run went).

- Navigation: no fix for FS_NAV_TIMEOUT -> thrust to zero and a STATUSTEXT. The failsafe is
  latched: when the fix comes back the vehicle does not fly on by itself; a mode change or a
  new arming clears it (explicit recovery).
- Ground station: nothing heard from SYSID_MYGCS for FS_GCS_TIMEOUT while armed, once it
  was heard -> FS_GCS_ENABLE: 0 off, 1 warn, 2 disarm, 3 depth hold (ALT_HOLD, as ArduSub),
  4 surface (SURFACE).
- Pilot input: a stream of pilot input that stops for FS_PILOT_TIMEOUT -> the sticks to
  neutral, "Lost manual control", and with FS_PILOT_INPUT 2 a disarm (ArduSub's default).
  ArduSub trips it even when no pilot ever spoke; here it needs a stream that stopped, so a
  vehicle flown by missions alone is never disarmed for want of a joystick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from autopilot.core.parameters import ParamSpec, declare

PARAMETERS = (
    declare(
        "FS_NAV_TIMEOUT", 1.0, 0.1, 60.0, "s", "navigation fix lost after this long without one"
    ),
    declare("FS_GCS_TIMEOUT", 5.0, 0.5, 120.0, "s", "ground station lost after this long unheard"),
    declare(
        "FS_GCS_ENABLE",
        1,
        0,
        4,
        "",
        "on ground-station loss: 0 off, 1 warn, 2 disarm, 3 depth hold, 4 surface",
        integer=True,
    ),
    declare(
        "FS_PILOT_INPUT",
        2,
        0,
        2,
        "",
        "on pilot-input loss: 0 off, 1 warn, 2 disarm",
        integer=True,
    ),
    declare("FS_PILOT_TIMEOUT", 3.0, 0.1, 3.0, "s", "pilot input lost after this long without it"),
)
_DEFAULT = {spec.name: spec.default for spec in PARAMETERS}


class GcsAction(IntEnum):
    OFF = 0
    WARN = 1
    DISARM = 2
    HOLD = 3
    SURFACE = 4


class PilotAction(IntEnum):
    OFF = 0
    WARN = 1
    DISARM = 2


@dataclass(frozen=True)
class FailsafeChange:
    """A failsafe tripped or cleared, for the commander to act on and announce."""

    kind: str
    tripped: bool
    text: str


class Failsafes:
    """The failsafe timers and latches, and their parameters."""

    def __init__(
        self,
        nav_timeout: float = _DEFAULT["FS_NAV_TIMEOUT"],
        gcs_timeout: float = _DEFAULT["FS_GCS_TIMEOUT"],
        gcs_action: int = int(_DEFAULT["FS_GCS_ENABLE"]),
    ) -> None:
        self.nav_timeout = nav_timeout
        self.gcs_timeout = gcs_timeout
        self.gcs_action = GcsAction(gcs_action)
        self.pilot_timeout = _DEFAULT["FS_PILOT_TIMEOUT"]
        self.pilot_action = PilotAction(int(_DEFAULT["FS_PILOT_INPUT"]))
        self.last_pilot = -math.inf
        self.pilot_lost = False
        self.last_fix = -math.inf
        self.last_gcs = -math.inf
        self.nav_lost = False
        self.nav_latched = False
        self.gcs_lost = False

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def apply_parameter(self, name: str, value: float) -> None:
        if name == "FS_NAV_TIMEOUT":
            self.nav_timeout = value
        elif name == "FS_GCS_TIMEOUT":
            self.gcs_timeout = value
        elif name == "FS_GCS_ENABLE":
            self.gcs_action = GcsAction(int(value))
        elif name == "FS_PILOT_TIMEOUT":
            self.pilot_timeout = value
        else:
            self.pilot_action = PilotAction(int(value))

    def fix_received(self, now: float) -> None:
        self.last_fix = now

    def gcs_heard(self, now: float) -> None:
        self.last_gcs = now

    def pilot_heard(self, now: float) -> None:
        self.last_pilot = now

    @property
    def fix_fresh(self) -> bool:
        return not self.nav_lost and math.isfinite(self.last_fix)

    def clear_latch(self) -> None:
        """An explicit recovery (mode change, arming) once the fix is back."""
        if not self.nav_lost:
            self.nav_latched = False

    @property
    def state(self) -> str:
        flags = (("nav", self.nav_latched), ("gcs", self.gcs_lost), ("pilot", self.pilot_lost))
        parts = [name for name, on in flags if on]
        return "+".join(parts) if parts else "none"

    @property
    def in_force(self) -> bool:
        """A failsafe holds the vehicle (HEARTBEAT system_status CRITICAL)."""
        return self.nav_latched or self.gcs_lost or self.pilot_lost

    def check(self, now: float, armed: bool, fix_age: float | None = None) -> list[FailsafeChange]:
        """Trip or clear: ``now`` is wall-clock time; ``fix_age`` (default ``now - last fix``)
        is how old the navigation fix is, in the time the caller judges it by."""
        events = []
        age = now - self.last_fix if fix_age is None else fix_age
        nav_lost = age > self.nav_timeout
        if nav_lost and not self.nav_lost and math.isfinite(self.last_fix):
            self.nav_lost = self.nav_latched = True
            events.append(FailsafeChange("nav", True, "Failsafe: navigation fix lost"))
        elif not nav_lost and self.nav_lost:
            self.nav_lost = False
            events.append(
                FailsafeChange("nav", False, "Navigation fix back: change mode to resume")
            )
        gcs_lost = math.isfinite(self.last_gcs) and now - self.last_gcs > self.gcs_timeout
        if gcs_lost and not self.gcs_lost and armed and self.gcs_action is not GcsAction.OFF:
            self.gcs_lost = True
            events.append(
                FailsafeChange("gcs", True, f"Failsafe: GCS lost, action {self.gcs_action.name}")
            )
        elif not gcs_lost and self.gcs_lost:
            self.gcs_lost = False
            events.append(FailsafeChange("gcs", False, "GCS link back"))
        silent = math.isfinite(self.last_pilot) and now - self.last_pilot > self.pilot_timeout
        if silent and not self.pilot_lost and self.pilot_action is not PilotAction.OFF:
            self.pilot_lost = True
            events.append(FailsafeChange("pilot", True, "Lost manual control"))
        elif not silent and self.pilot_lost:
            self.pilot_lost = False
            events.append(FailsafeChange("pilot", False, "Manual control back"))
        return events
