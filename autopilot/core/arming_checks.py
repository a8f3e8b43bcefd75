"""The pre-arm checks and ARMING_CHECK, as ArduPilot's AP_Arming (with AP_Arming_Sub's INS check).

ARMING_CHECK is AP_Arming's bitmask (AP_Arming.h ArmingChecks: bit 0 all, 1 barometer,
2 compass, 3 GPS lock, 4 INS, 5 parameters, 6 RC, 7 board voltage, 8 battery level, ...,
20 OSD), default 1 (all), 0 for none: QGroundControl's Sub Safety page shows it as a bitmask
whose first entry is "all" and warns while it is not 1. A check runs when bit 0 or its own bit
is set (AP_Arming::check_enabled). This vehicle's checks and their bits:

- INS (4): the navigation. ArduSub's AP_Arming_Sub::ins_checks refuses while the AHRS is not
  healthy; here, without a fresh navigation fix (the ideal pose, or the estimator not started),
  and while the estimate's test ratios or uncertainty are at or over FS_EKF_THRESH
  (``EkfFailsafe.arming_problem``).
- Battery level (8): a battery below a failsafe threshold now (AP_BattMonitor's arming check).

The other bits are accepted and check nothing: the vehicle has no barometer, RC receiver,
logging or the rest to check. A pre-arm text begins "PreArm: " as AP_Arming::check_failed
writes it, except the two this vehicle had before ("Arming refused: ..."), which scripts and
tests already match.
"""

from __future__ import annotations

from autopilot.core.failsafe import Failsafes
from autopilot.core.parameters import ParamSpec, apply_defaults, declare

CHECK_ALL = 1 << 0
CHECK_INS = 1 << 4
CHECK_BATTERY = 1 << 8
CHECK_BITS = (1 << 21) - 1
"""Every bit AP_Arming knows (ARMING_CHECK_ALL to ARMING_CHECK_OSD)."""

PARAMETERS = (
    declare(
        "ARMING_CHECK", CHECK_ALL, 0, CHECK_BITS, "",
        "pre-arm checks: bitmask as ArduPilot's, 1 all, 16 navigation (INS), "
        "256 battery, 0 none",
        integer=True, field="mask",
    ),
)  # fmt: skip


class ArmingChecks:
    """What forbids arming now, as the enabled checks find it."""

    def __init__(self, failsafes: Failsafes) -> None:
        self.failsafes = failsafes
        self.mask: int
        apply_defaults(self)

    def parameters(self) -> tuple[ParamSpec, ...]:
        return PARAMETERS

    def enabled(self, check: int) -> bool:
        return bool(self.mask & (CHECK_ALL | check))

    def problem(self) -> str | None:
        """The first check that fails, as the ground station is told it; None to arm."""
        fs = self.failsafes
        if self.enabled(CHECK_INS):
            if not fs.fix_fresh:
                return "Arming refused: no navigation fix"
            ekf = fs.ekf.arming_problem()
            if ekf is not None:
                return f"PreArm: {ekf}"
        if self.enabled(CHECK_BATTERY):
            battery = fs.battery.arming_problem()
            if battery is not None:
                return f"Arming refused: {battery}"
        return None
