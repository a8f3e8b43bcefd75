"""The electronics enclosure's failsafes, as ArduSub's: a leak, and the internal pressure and
temperature over their limits.

Pure, judged on the readings' own time (simulation time): the leak detector's wet or dry
(``leak_received``), the internal barometer's pressure and temperature (``baro_received``).
Sources: ArduSub/failsafe.cpp (failsafe_leak_check, failsafe_internal_pressure_check,
failsafe_internal_temperature_check), ArduSub/Parameters.cpp and config.h (FS_LEAK_ENABLE,
FS_PRESS_*, FS_TEMP_* and their defaults), libraries/AP_LeakDetector (LEAK1_*, the 3 s
cooldown).

- Leak: the detector stays wet ``LEAK_COOLDOWN_S`` after its last wet reading. While wet and
  FS_LEAK_ENABLE is not 0, "Leak Detected" at CRITICAL every ``LEAK_WARN_S``; the
  failsafe trips once per leak and with FS_LEAK_ENABLE 2 enters SURFACE if armed. Dry again
  (or disabled), it clears silently, as ArduSub's does.
- Internal pressure and temperature (warn only, as ArduSub's): at or over FS_PRESS_MAX
  (FS_TEMP_MAX) for more than ``OVER_LIMIT_S`` the failsafe is in force; while it is, "Internal
  pressure critical!" ("Internal temperature critical!") at WARNING every ``CRITICAL_WARN_S``,
  the first that long after the last reading under the limit. One reading under it clears it.
  ArduSub leaves a disabled one's state as it was; here disabling clears it.
"""

from __future__ import annotations

import math
from enum import IntEnum

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe_change import FailsafeChange
from autopilot.core.parameters import ParamSpec, apply_defaults, declare

LEAK_COOLDOWN_S = 3.0
"""AP_LeakDetector's LEAKDETECTOR_COOLDOWN_MS: wet this long after the last wet reading."""
LEAK_WARN_S = 20.0
"""failsafe_leak_check repeats "Leak Detected" this often while wet."""
OVER_LIMIT_S = 2.0
"""The internal checks trip after this long with no reading under the limit."""
CRITICAL_WARN_S = 30.0
"""The internal checks warn this often, the first this long after the last good reading."""
LEAK_TEXT = "Leak Detected"
NO_PIN = -1
"""LEAK1_PIN -1: no detector on a pin. This vehicle's detector reports over MAVLink, as ArduSub
takes one in a separate enclosure (GCS_MAVLINK_Sub: SYS_STATUS with MAV_SYS_STATUS_SENSOR_LEAK
enabled and not healthy), whatever LEAK1_PIN says; another pin is refused, there is none."""
DRY_LOW = 0
"""LEAK1_LOGIC: the pin level when dry, which means nothing without a pin (only 0)."""


class LeakAction(IntEnum):
    """FS_LEAK_ENABLE."""

    DISABLED = 0
    WARN = 1
    SURFACE = 2


def _warn_only(name: str, watch: str) -> ParamSpec:
    return declare(
        f"FS_{name}_ENABLE", 0, 0, 1, "", f"internal {watch} failsafe: 0 off, 1 warn",
        integer=True, field=f"{watch}.enabled", convert=bool,
    )  # fmt: skip


PARAMETERS = (
    declare(
        "FS_LEAK_ENABLE", 1, 0, 2, "", "on a leak: 0 off, 1 warn, 2 surface",
        integer=True, field="leak.action", convert=LeakAction,
    ),
    declare(
        "LEAK1_PIN", NO_PIN, NO_PIN, NO_PIN, "",
        "pin of leak detector 1: none, the detector reports over MAVLink (fixed)",
        integer=True, field="leak.pin",
    ),
    declare(
        "LEAK1_LOGIC", DRY_LOW, DRY_LOW, DRY_LOW, "",
        "pin level of leak detector 1 when dry: unused without a pin (fixed)",
        integer=True, field="leak.dry_logic",
    ),
    _warn_only("PRESS", "pressure"),
    declare(
        "FS_PRESS_MAX", 105000, 0, 1_000_000, "Pa",
        "internal pressure failsafe threshold (absolute pressure in the enclosure)",
        integer=True, field="pressure.limit",
    ),
    _warn_only("TEMP", "temperature"),
    declare(
        "FS_TEMP_MAX", 62, 0, 127, "degC", "internal temperature failsafe threshold",
        integer=True, field="temperature.limit",
    ),
)  # fmt: skip


class LeakDetector:
    """AP_LeakDetector with ArduSub's leak failsafe on top."""

    def __init__(self) -> None:
        self.action = LeakAction.WARN
        self.pin = NO_PIN
        self.dry_logic = DRY_LOW
        self.detected = False
        """The failsafe is in force (ArduSub's failsafe.leak)."""
        self._last_wet = -math.inf
        self._last_warn = -math.inf
        self._reading: tuple[float, bool] | None = None

    @property
    def wet(self) -> bool:
        """The detector's status at its newest reading (the cooldown included)."""
        return self._reading is not None and self._reading[0] < self._last_wet + LEAK_COOLDOWN_S

    def received(self, t: float, wet: bool) -> None:
        if wet:
            self._last_wet = t
        self._reading = (t, wet)

    def check(self) -> list[FailsafeChange]:
        """The texts the newest reading calls for (nothing between readings)."""
        reading, self._reading = self._reading, None
        if reading is None:
            return []
        t, _ = reading
        if not t < self._last_wet + LEAK_COOLDOWN_S or self.action is LeakAction.DISABLED:
            self.detected = False
            return []
        first = not self.detected
        self.detected = True
        if first or t >= self._last_warn + LEAK_WARN_S:
            self._last_warn = t
            return [FailsafeChange("leak", first, LEAK_TEXT, mavlink.MAV_SEVERITY_CRITICAL)]
        return []


class LimitWatch:
    """failsafe_internal_pressure_check and its temperature twin: one reading against a limit."""

    def __init__(self, name: str, text: str) -> None:
        self.name = name
        self.text = text
        self.enabled = False
        self.limit = 0.0
        self.tripped = False
        self._good: float | None = None
        self._warned = -math.inf

    def check(self, t: float, value: float) -> list[FailsafeChange]:
        if not self.enabled:
            self.tripped = False
            self._good = None
            return []
        if value < self.limit:
            self._good = self._warned = t
            self.tripped = False
            return []
        if self._good is None:
            self._good = self._warned = t
        if t > self._good + OVER_LIMIT_S:
            self.tripped = True
        if self.tripped and t > self._warned + CRITICAL_WARN_S:
            self._warned = t
            return [FailsafeChange(self.name, True, self.text, mavlink.MAV_SEVERITY_WARNING)]
        return []


class EnclosureFailsafes:
    """The leak detector and the internal barometer's two watches, and their parameters."""

    def __init__(self) -> None:
        self.leak = LeakDetector()
        self.pressure = LimitWatch("pressure", "Internal pressure critical!")
        self.temperature = LimitWatch("temperature", "Internal temperature critical!")
        apply_defaults(self)
        self._baro: tuple[float, float, float] | None = None

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def leak_received(self, t: float, wet: bool) -> None:
        self.leak.received(t, wet)

    def baro_received(self, t: float, pressure_pa: float, temperature_c: float) -> None:
        self._baro = (t, pressure_pa, temperature_c)

    @property
    def in_force(self) -> bool:
        """A leak or an internal limit in force (ArduSub's any_failsafe_triggered counts
        failsafe.leak, internal_pressure and internal_temperature)."""
        return self.leak.detected or self.pressure.tripped or self.temperature.tripped

    @property
    def state(self) -> list[str]:
        flags = (("leak", self.leak.detected), ("pressure", self.pressure.tripped),
                 ("temperature", self.temperature.tripped))  # fmt: skip
        return [name for name, on in flags if on]

    def check(self) -> list[FailsafeChange]:
        """The texts the newest readings call for."""
        alerts = self.leak.check()
        baro, self._baro = self._baro, None
        if baro is not None:
            t, pressure, temperature = baro
            alerts += self.pressure.check(t, pressure)
            alerts += self.temperature.check(t, temperature)
        return alerts
