"""The EKF failsafe and the EKF pre-arm check, as ArduSub's, on the navigation estimator's health.

Sources: ArduSub/failsafe.cpp (failsafe_ekf_check), ArduSub/Parameters.cpp and config.h
(FS_EKF_ACTION 0 disabled, 1 warn only, 2 disarm; FS_EKF_THRESH 0.8, "Strict" 0.6 to "Relaxed"
1.0), AP_NavEKF3_Outputs.cpp (getVariances: the innovation test ratios the threshold is compared
with), AP_Arming_Copter (the variance texts of the pre-arm check FS_EKF_THRESH also serves).

Pure, judged in simulation time (the Navigator's ``t``) every ``CHECK_PERIOD_S``, on
``Navigator.health()``:

- Bad while the compass or velocity test ratio (EKF_STATUS_REPORT's compass_variance and
  velocity_variance, ArduSub's two) or the estimate's ``uncertainty`` is at or over
  FS_EKF_THRESH. The uncertainty (heading, velocity and position SD over their NAV_*_ERR_MAX;
  1 is the limit of a usable estimate) counts because a test ratio stays small while the
  uncertainty grows in a DVL outage.
- Bad for ``BAD_FOR_S`` with no good check in between trips it, once: "EKF bad" at WARNING
  (at DEBUG within ``WARN_EVERY_S`` of the last warning, where ArduSub says nothing) and, with
  FS_EKF_ACTION 2, a disarm. A good check clears it, with an INFO line.
- Judged while armed only, as ArduCopter's ekf_check (ArduSub's runs disarmed too): an
  estimate converging after the start is for the pre-arm check, not a failsafe a ground
  station speaks aloud. A disarm clears it.
- FS_EKF_ACTION 0 judges nothing. ArduSub ships 0; the default here is 1 (warn), as the
  estimator is in the loop and the pilot should hear that it went bad.
- Without a Navigator (the ideal pose, whose health is perfect) there is nothing to judge.

The pre-arm check (``arming_problem``) refuses while a test ratio or the uncertainty is at or
over FS_EKF_THRESH, whatever FS_EKF_ACTION says, with ArduPilot's texts ("EKF compass
variance", ..., in AP_Arming_Copter's order; "EKF uncertainty" is this vehicle's).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from enum import IntEnum

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.failsafe_change import FailsafeChange
from autopilot.core.navigation import NavHealth, Navigator
from autopilot.core.parameters import ParamSpec, apply_defaults, declare

CHECK_PERIOD_S = 0.1
"""How often the estimate is judged: ArduSub's scheduler runs failsafe_ekf_check at 10 Hz (and
the estimator's health costs a covariance sync, not to be paid every control tick)."""
SLACK_S = 1e-9
"""Float rounding of summed tick times."""
BAD_FOR_S = 2.0
"""failsafe_ekf_check trips after this long bad ("Bad EKF for 2 solid seconds")."""
WARN_EVERY_S = 20.0
"""The trip's text is not repeated within this long (ArduSub's last_ekf_warn_ms)."""
EKF_BAD_TEXT = "EKF bad"
EKF_GOOD_TEXT = "EKF variances back under FS_EKF_THRESH"


class EkfAction(IntEnum):
    """FS_EKF_ACTION, ArduSub's values."""

    DISABLED = 0
    WARN = 1
    DISARM = 2


PARAMETERS = (
    declare(
        "FS_EKF_ACTION", EkfAction.WARN, 0, 2, "",
        "on a bad navigation estimate for 2 s while armed: 0 off, 1 warn, 2 disarm",
        integer=True, field="action", convert=EkfAction,
    ),
    declare(
        "FS_EKF_THRESH", 0.8, 0.6, 1.0, "",
        "EKF test ratio and uncertainty judged bad (failsafe and pre-arm check)",
        field="threshold",
    ),
)  # fmt: skip


def no_navigator() -> Navigator | None:
    return None


class EkfFailsafe:
    """ArduSub's failsafe_ekf_check and the EKF pre-arm check, on the vehicle's Navigator.

    ``navigator_of`` gives the estimator in the loop, or None with the ideal pose; the vehicle
    wires it to its own (``Onboard.navigator``)."""

    def __init__(self) -> None:
        self.action: EkfAction
        self.threshold: float
        apply_defaults(self)
        self.navigator_of: Callable[[], Navigator | None] = no_navigator
        self.bad = False
        """The failsafe is in force (ArduSub's failsafe.ekf)."""
        self._good_t = -math.inf
        self._warned_t = -math.inf
        self._next_t = -math.inf

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def over(self, health: NavHealth) -> bool:
        """A figure the failsafe looks at is at or over FS_EKF_THRESH."""
        t = self.threshold
        return (
            not health.compass_variance < t
            or not health.velocity_variance < t
            or not health.uncertainty < t
        )

    def check(self, armed: bool) -> FailsafeChange | None:
        """Trip or clear on the estimate now (None when nothing changes)."""
        nav = self.navigator_of()
        if nav is None or not armed or self.action is EkfAction.DISABLED:
            self._good_t = math.inf if nav is None else nav.t
            return self._clear()
        t = nav.t
        if t < self._next_t:
            return None
        self._next_t = t + CHECK_PERIOD_S - SLACK_S
        if not self.over(nav.health()):
            self._good_t = t
            return self._clear()
        if not math.isfinite(self._good_t):
            self._good_t = t
        if self.bad or t < self._good_t + BAD_FOR_S:
            return None
        self.bad = True
        if t < self._warned_t + WARN_EVERY_S:
            return FailsafeChange("ekf", True, EKF_BAD_TEXT, mavlink.MAV_SEVERITY_DEBUG)
        self._warned_t = t
        return FailsafeChange("ekf", True, EKF_BAD_TEXT, mavlink.MAV_SEVERITY_WARNING)

    def _clear(self) -> FailsafeChange | None:
        if not self.bad:
            return None
        self.bad = False
        return FailsafeChange("ekf", False, EKF_GOOD_TEXT)

    def arming_problem(self) -> str | None:
        """Why the estimate forbids arming (ArduPilot's text), or None."""
        nav = self.navigator_of()
        if nav is None:
            return None
        health = nav.health()
        t = self.threshold
        for what, ratio in (
            ("compass", health.compass_variance),
            ("position", health.pos_horiz_variance),
            ("velocity", health.velocity_variance),
            ("height", health.pos_vert_variance),
        ):
            if not ratio < t:
                return f"EKF {what} variance"
        if not health.uncertainty < t:
            return f"EKF uncertainty {health.uncertainty:.2f} (FS_EKF_THRESH {t:g})"
        return None
