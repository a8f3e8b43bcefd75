"""Failsafes in the manner of ArduSub: a lost navigation fix, ground station or pilot, a low or
critical battery.

Pure: ``check(now, armed, fix_age)`` returns what tripped or cleared. The ground station's
and the pilot's silences are judged on the wall clock ``now`` (both live in wall time). The
fix's age is the caller's: wall-clock time since the last fix in real time, simulation time
in lockstep and at a speedup (never less than the simulator's wall-clock silence, so a dead
simulator trips it however fast the run went). The battery is judged on its readings' own
time, simulation time.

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
- Battery (``BatteryMonitor``): AP_BattMonitor's failsafe as ArduSub uses it.
- The navigation estimate (``autopilot.core.ekf_failsafe``): ArduSub's EKF failsafe on the
  estimator's test ratios and uncertainty, judged in simulation time.
- The enclosure (``autopilot.core.enclosure_failsafe``): a leak, the internal pressure and
  temperature, judged on their readings' simulation time.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import TYPE_CHECKING

from autopilot.core.ekf_failsafe import EkfFailsafe
from autopilot.core.enclosure_failsafe import EnclosureFailsafes
from autopilot.core.failsafe_change import FailsafeChange
from autopilot.core.parameters import ParamSpec, apply_defaults, declare
from auvlink.mavlink.statustext import NAV_FAILSAFE_TEXT
from auvlink.records import BatteryReading

if TYPE_CHECKING:
    from auvlink.vehicle import BatterySpec  # the type only: loading a vehicle is I/O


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


PARAMETERS = (
    declare(
        "FS_NAV_TIMEOUT", 1.0, 0.1, 60.0, "s", "navigation fix lost after this long without one",
        field="nav_timeout",
    ),
    declare(
        "FS_GCS_TIMEOUT", 5.0, 0.5, 120.0, "s", "ground station lost after this long unheard",
        field="gcs_timeout",
    ),
    declare(
        "FS_GCS_ENABLE", 1, 0, 4, "",
        "on ground-station loss: 0 off, 1 warn, 2 disarm, 3 depth hold, 4 surface",
        integer=True, field="gcs_action", convert=GcsAction,
    ),
    declare(
        "FS_PILOT_INPUT", 2, 0, 2, "", "on pilot-input loss: 0 off, 1 warn, 2 disarm",
        integer=True, field="pilot_action", convert=PilotAction,
    ),
    declare(
        "FS_PILOT_TIMEOUT", 3.0, 0.1, 3.0, "s", "pilot input lost after this long without it",
        field="pilot_timeout",
    ),
)  # fmt: skip
_DEFAULT = {spec.name: spec.default for spec in PARAMETERS}


class BatteryAction(IntEnum):
    """BATT_FS_LOW_ACT and BATT_FS_CRT_ACT: ArduSub's Failsafe_Action."""

    NONE = 0
    WARN = 1
    DISARM = 2
    SURFACE = 3


class BatteryLevel(IntEnum):
    """AP_BattMonitor's failsafe states, in the order they escalate."""

    NONE = 0
    LOW = 1
    CRITICAL = 2


ACTION_PRIORITY = (BatteryAction.DISARM, BatteryAction.SURFACE, BatteryAction.WARN,
                   BatteryAction.NONE)  # fmt: skip
"""ArduSub's _failsafe_priorities, highest first: a later trip acts only if its action ranks
at least as high as the one taken before (a critical 'warn' after a low 'surface' does not
undo the surfacing)."""


MONITOR_NONE = 0
MONITOR_SMART = 7
"""BATT_MONITOR of the simulated pack: it reports its own voltage, current and charge used, as a
smart battery does; of AP_BattMonitor's types that is SMBus-Generic (7)."""
CAPACITY_MAX_MAH = 10_000_000


def _monitor_type(has_battery: bool):
    """BATT_MONITOR's converter: the vehicle's one monitor type, or 0 (off); True when on."""

    def monitor_on(value: float) -> bool:
        if value == MONITOR_NONE:
            return False
        if not has_battery:
            raise ValueError("the vehicle has no battery to monitor (only 0)")
        if value != MONITOR_SMART:
            raise ValueError(
                f"the vehicle's battery is a smart battery ({MONITOR_SMART}, SMBus-Generic); "
                "0 turns the monitor off"
            )
        return True

    return monitor_on


def battery_parameters(spec: BatterySpec | None) -> tuple[ParamSpec, ...]:
    """AP_BattMonitor's failsafe parameters, with defaults for the vehicle's pack.

    ArduSub ships every threshold at 0 (off) and both actions at 0, for a pack it does not
    know. The vehicle file describes this one, so the defaults are set for it: low at 20 %
    of the capacity left or the resting voltage of 10 % charge, critical at 10 % or the
    voltage of 5 %; low warns, critical surfaces. BATT_MONITOR is the pack's type (or 0: no
    monitor, no failsafe, no battery in SYS_STATUS and BATTERY_STATUS) and BATT_CAPACITY its
    capacity from the vehicle file. Without a battery every threshold is 0 and nothing trips.
    """
    monitor = MONITOR_NONE if spec is None else MONITOR_SMART
    capacity = 0.0 if spec is None else round(spec.capacity_mah)
    if spec is None:
        low_v = crt_v = low_mah = crt_mah = 0.0
    else:
        low_v = round(spec.open_circuit_voltage(0.10), 1)
        crt_v = round(spec.open_circuit_voltage(0.05), 1)
        low_mah, crt_mah = round(0.2 * spec.capacity_mah), round(0.1 * spec.capacity_mah)
    actions = "0 none, 1 warn, 2 disarm, 3 surface"
    return (
        declare("BATT_MONITOR", monitor, 0, MONITOR_SMART if spec else 0, "",
                f"battery monitor: {MONITOR_SMART} the vehicle's smart battery, 0 off",
                integer=True, field="enabled", convert=_monitor_type(spec is not None)),
        declare("BATT_CAPACITY", capacity, 0, CAPACITY_MAX_MAH, "mAh",
                "capacity of the pack when full, for BATT_LOW_MAH and BATT_CRT_MAH (0 unknown)",
                integer=True, field="capacity_mah"),
        declare("BATT_LOW_VOLT", low_v, 0.0, 1000.0, "V",
                "low battery once the voltage stays below this for BATT_LOW_TIMER (0 off)",
                field="low_voltage"),
        declare("BATT_LOW_MAH", low_mah, 0.0, 1e7, "mAh",
                "low battery once less than this is left of the capacity (0 off)",
                field="low_mah"),
        declare("BATT_CRT_VOLT", crt_v, 0.0, 1000.0, "V",
                "critical battery once the voltage stays below this for BATT_LOW_TIMER (0 off)",
                field="critical_voltage"),
        declare("BATT_CRT_MAH", crt_mah, 0.0, 1e7, "mAh",
                "critical battery once less than this is left of the capacity (0 off)",
                field="critical_mah"),
        declare("BATT_LOW_TIMER", 10, 0, 120, "s",
                "how long (simulation time) below a voltage threshold trips it; 0: never",
                integer=True, field="timer"),
        declare("BATT_FS_LOW_ACT", 1, 0, 3, "", f"on low battery: {actions}", integer=True,
                field="low_action", convert=BatteryAction),
        declare("BATT_FS_CRT_ACT", 3, 0, 3, "", f"on critical battery: {actions}",
                integer=True, field="critical_action", convert=BatteryAction),
    )  # fmt: skip


class BatteryMonitor:
    """AP_BattMonitor's failsafe for one battery, as ArduSub uses it.

    Judged on each new reading, while armed only: critical before low; a voltage below
    BATT_CRT_VOLT or BATT_LOW_VOLT counts once it has stayed there longer than
    BATT_LOW_TIMER (the sag of a hard manoeuvre does not trip it; the timer runs on the
    readings' simulation time), less left than BATT_CRT_MAH or BATT_LOW_MAH (BATT_CAPACITY
    less what the battery says it used) at once; BATT_MONITOR 0 turns it off. Each level trips
    once and stays, as in ArduPilot until a reboot; it announces ``Battery 1 is low 44.10V used
    48000 mAh`` and calls for its action (``action``), subject to ``ACTION_PRIORITY``.
    """

    def __init__(self, spec: BatterySpec | None = None) -> None:
        self.specs = battery_parameters(spec)
        self.level = BatteryLevel.NONE
        self.action = BatteryAction.NONE
        """What the last trip calls for (NONE when outranked by an earlier action)."""
        self._enabled = spec is not None
        self.capacity_mah = 0.0
        apply_defaults(self)
        self.reading: BatteryReading | None = None
        self._fresh = False
        self._low_since: float | None = None
        self._critical_since: float | None = None
        self._acted = len(ACTION_PRIORITY)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return self.specs

    @property
    def enabled(self) -> bool:
        """BATT_MONITOR is not 0: readings are judged, and reported to ground stations."""
        return self._enabled

    @enabled.setter
    def enabled(self, on: bool) -> None:
        if not on:  # no monitor, nothing known: what tripped is forgotten
            self.level, self.action = BatteryLevel.NONE, BatteryAction.NONE
            self._acted = len(ACTION_PRIORITY)
        self._enabled = on

    def received(self, reading: BatteryReading) -> None:
        self.reading = reading
        self._fresh = True

    def check(self, armed: bool) -> FailsafeChange | None:
        """The trip the newest reading makes, if any (None between readings)."""
        if not self._fresh:
            return None
        self._fresh = False
        r = self.reading
        assert r is not None
        if not armed or not self.enabled:
            self._low_since = self._critical_since = None
            return None
        left = self._left(r)
        self._critical_since = self._since(self._critical_since, r, self.critical_voltage)
        self._low_since = self._since(self._low_since, r, self.low_voltage)
        if self._held(self._critical_since, r) or _short(left, self.critical_mah):
            level = BatteryLevel.CRITICAL
        elif self._held(self._low_since, r) or _short(left, self.low_mah):
            level = BatteryLevel.LOW
        else:
            return None
        if level <= self.level:
            return None
        self.level = level
        action = self.low_action if level is BatteryLevel.LOW else self.critical_action
        rank = ACTION_PRIORITY.index(action)
        self.action = action if rank <= self._acted else BatteryAction.NONE
        self._acted = min(self._acted, rank)
        word = "low" if level is BatteryLevel.LOW else "critical"
        return FailsafeChange(
            "battery", True, f"Battery 1 is {word} {r.voltage:.2f}V used {r.consumed_mah:.0f} mAh"
        )

    def arming_problem(self) -> str | None:
        """Why the newest reading forbids arming, or None: a voltage or a charge below a
        threshold now, without the timer (AP_BattMonitor's arming check, which refuses
        ``Battery 1 low voltage failsafe`` and its like). A fresh pack arms again, whatever
        tripped before."""
        r = self.reading
        if r is None or not self.enabled:
            return None
        left = self._left(r)
        for word, volts, mah in (
            ("critical", self.critical_voltage, self.critical_mah),
            ("low", self.low_voltage, self.low_mah),
        ):
            if r.voltage > 0.0 and volts > 0.0 and r.voltage < volts:
                return f"Battery 1 {word} voltage failsafe"
            if _short(left, mah):
                return f"Battery 1 {word} capacity failsafe"
        return None

    def _left(self, r: BatteryReading) -> float:
        """mAh left by BATT_CAPACITY (NaN when it or the charge used is unknown: no trip)."""
        if self.capacity_mah <= 0.0:
            return math.nan
        return self.capacity_mah - r.consumed_mah

    @staticmethod
    def _since(since: float | None, r: BatteryReading, threshold: float) -> float | None:
        """When the voltage went below ``threshold`` (None while it is above)."""
        below = r.voltage > 0.0 and threshold > 0.0 and r.voltage < threshold
        if not below:
            return None
        return r.t if since is None else since

    def _held(self, since: float | None, r: BatteryReading) -> bool:
        return since is not None and self.timer > 0 and r.t - since > self.timer


def _short(left_mah: float, threshold: float) -> bool:
    """Less than a (non-zero) capacity threshold left; an unknown charge is never short."""
    return threshold > 0.0 and left_mah < threshold


class Failsafes:
    """The failsafe timers and latches, and their parameters."""

    def __init__(
        self,
        nav_timeout: float = _DEFAULT["FS_NAV_TIMEOUT"],
        gcs_timeout: float = _DEFAULT["FS_GCS_TIMEOUT"],
        gcs_action: int = int(_DEFAULT["FS_GCS_ENABLE"]),
        battery: BatterySpec | None = None,
    ) -> None:
        self.nav_timeout = nav_timeout
        self.gcs_timeout = gcs_timeout
        self.gcs_action = GcsAction(gcs_action)
        self.battery = BatteryMonitor(battery)
        self.enclosure = EnclosureFailsafes()
        self.ekf = EkfFailsafe()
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
        """The timers' and actions' parameters; the battery monitor owns its own."""
        return PARAMETERS

    def fix_received(self, now: float) -> None:
        self.last_fix = now

    def gcs_heard(self, now: float) -> None:
        self.last_gcs = now

    def pilot_heard(self, now: float) -> None:
        self.last_pilot = now

    def battery_received(self, reading: BatteryReading) -> None:
        self.battery.received(reading)

    def leak_received(self, t: float, wet: bool) -> None:
        """The leak detector's reading at simulation time ``t``."""
        self.enclosure.leak_received(t, wet)

    def baro_received(self, t: float, pressure_pa: float, temperature_c: float) -> None:
        """The internal barometer's reading (the enclosure's air) at simulation time ``t``."""
        self.enclosure.baro_received(t, pressure_pa, temperature_c)

    @property
    def battery_action(self) -> BatteryAction:
        """What the latest battery trip calls for."""
        return self.battery.action

    @property
    def fix_fresh(self) -> bool:
        return not self.nav_lost and math.isfinite(self.last_fix)

    def clear_latch(self) -> None:
        """An explicit recovery (mode change, arming) once the fix is back."""
        if not self.nav_lost:
            self.nav_latched = False

    @property
    def state(self) -> str:
        battery = f"battery-{self.battery.level.name.lower()}"
        flags = (
            ("nav", self.nav_latched),
            ("ekf", self.ekf.bad),
            ("gcs", self.gcs_lost),
            ("pilot", self.pilot_lost),
            (battery, self.battery.level),
        )
        parts = [name for name, on in flags if on] + self.enclosure.state
        return "+".join(parts) if parts else "none"

    @property
    def in_force(self) -> bool:
        """A failsafe holds the vehicle, its estimate is bad, its battery is low or its
        enclosure leaks or is over a limit (HEARTBEAT system_status CRITICAL, as ArduSub's
        any_failsafe_triggered, which counts failsafe.ekf)."""
        return (
            self.nav_latched
            or self.ekf.bad
            or self.gcs_lost
            or self.pilot_lost
            or self.battery.level > BatteryLevel.NONE
            or self.enclosure.in_force
        )

    def check(self, now: float, armed: bool, fix_age: float | None = None) -> list[FailsafeChange]:
        """Trip or clear: ``now`` is wall-clock time; ``fix_age`` (default ``now - last fix``)
        is how old the navigation fix is, in the time the caller judges it by."""
        events = []
        age = now - self.last_fix if fix_age is None else fix_age
        nav_lost = age > self.nav_timeout
        if nav_lost and not self.nav_lost and math.isfinite(self.last_fix):
            self.nav_lost = self.nav_latched = True
            events.append(FailsafeChange("nav", True, NAV_FAILSAFE_TEXT))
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
        for change in (self.battery.check(armed), self.ekf.check(armed)):
            if change is not None:
                events.append(change)
        return events + self.enclosure.check()
