"""EKF_STATUS_REPORT: the navigation estimate's flags and innovation test ratios, as ArduPilot's
EKF3 reports them (AP_NavEKF3_Outputs.cpp send_status_report; an ardupilotmega message).

The variances are the test ratios of the last update of each kind (innovation over its gate,
as EKF3's getVariances gives them; above 1 the reading was gated): velocity (the DVL),
horizontal position (the larger of GPS and USBL), vertical position (the depth sensor),
compass; terrain_alt_variance 0, as EKF3 sends it without a rangefinder for height. The flags
are EKF3's filterStatus on this estimator: attitude while the heading SD is under
NAV_HDG_ERR_MAX; horizontal velocity while a velocity or position reading has been fused and
the velocity SD is under NAV_VEL_ERR_MAX, vertical velocity likewise with a depth or DVL
reading; relative horizontal position under NAV_POS_ERR_MAX with such aiding, absolute once a
GPS or USBL fix tied it to the earth; vertical position (POS_VERT_ABS) while a depth was fused
in the last ``HEIGHT_TIMEOUT_S``; CONST_POS_MODE while nothing but the IMU and compass has come
(EKF3's AID_NONE); the predicted flags equal the present ones (EKF3 sets them at least as
these); UNINITIALIZED before the estimator started. DroneKit's ``is_armable`` reads
PRED_POS_HORIZ_ABS and ``ekf_ok`` POS_HORIZ_ABS and CONST_POS_MODE; QGroundControl shows the
variances. With the ideal pose (``sitl --nav ideal``), an external navigation source of perfect
health: every estimate flag and zero variances while fixes come, as ArduPilot's SITL AHRS.
Streamed in ArduSub's EXTRA3 group at its default, as BATTERY_STATUS.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from autopilot.core.navigation.history import DEPTH, DVL, GPS, USBL
from autopilot.mavlink.streams import Stream

if TYPE_CHECKING:
    from autopilot.core.navigation import Navigator
    from autopilot.mavlink.onboard import Onboard

MESSAGE = "EKF_STATUS_REPORT"
STREAM = Stream(MESSAGE, 1.0, 2.0)
HEIGHT_TIMEOUT_S = 5.0
"""EKF3's hgtRetryTime: without a height reading this long its vertical position times out."""
IDEAL = (
    mavlink.EKF_ATTITUDE
    | mavlink.EKF_VELOCITY_HORIZ
    | mavlink.EKF_VELOCITY_VERT
    | mavlink.EKF_POS_HORIZ_REL
    | mavlink.EKF_POS_HORIZ_ABS
    | mavlink.EKF_POS_VERT_ABS
    | mavlink.EKF_PRED_POS_HORIZ_REL
    | mavlink.EKF_PRED_POS_HORIZ_ABS
)
"""The ideal pose's flags: every estimate good (AP_AHRS_SIM's, without terrain)."""


def estimator_flags(nav: Navigator) -> int:
    """EKF3's filterStatus flags for this estimator (module docstring)."""
    health = nav.health()
    fused = {name: nav.stats[name].fused > 0 for name in (DEPTH, DVL, GPS, USBL)}
    absolute = fused[GPS] or fused[USBL]
    horizontal = absolute or fused[DVL]
    flags = mavlink.EKF_ATTITUDE if health.attitude_ok else 0
    if health.velocity_ok and horizontal:
        flags |= mavlink.EKF_VELOCITY_HORIZ
    if health.velocity_ok and (fused[DEPTH] or fused[DVL]):
        flags |= mavlink.EKF_VELOCITY_VERT
    if health.position_ok and horizontal:
        flags |= mavlink.EKF_POS_HORIZ_REL | mavlink.EKF_PRED_POS_HORIZ_REL
    if health.position_ok and absolute:
        flags |= mavlink.EKF_POS_HORIZ_ABS | mavlink.EKF_PRED_POS_HORIZ_ABS
    if nav.t - nav.stats[DEPTH].last_t <= HEIGHT_TIMEOUT_S:
        flags |= mavlink.EKF_POS_VERT_ABS
    if not (horizontal or fused[DEPTH]):
        flags |= mavlink.EKF_CONST_POS_MODE
    return flags


def filter_flags(v: Onboard) -> int:
    """The flags the vehicle reports now: the estimator's, the ideal pose's, or UNINITIALIZED
    before the first fix (none once fixes stopped coming)."""
    if v.navigator is not None:
        return estimator_flags(v.navigator)
    if v.failsafes.fix_fresh:
        return IDEAL
    return mavlink.EKF_UNINITIALIZED if not math.isfinite(v.failsafes.last_fix) else 0


def filter_healthy(v: Onboard) -> bool:
    """The estimate can be flown on (SYS_STATUS's AHRS bit, ArduPilot's ahrs.healthy()):
    attitude and horizontal position good."""
    good = mavlink.EKF_ATTITUDE | mavlink.EKF_POS_HORIZ_REL
    return filter_flags(v) & good == good


def build(v: Onboard) -> mavlink.MAVLink_ekf_status_report_message:
    if v.navigator is None:
        ratios = (0.0, 0.0, 0.0, 0.0)
    else:
        h = v.navigator.health()
        ratios = (h.velocity_variance, h.pos_horiz_variance, h.pos_vert_variance,
                  h.compass_variance)  # fmt: skip
    return mavlink.MAVLink_ekf_status_report_message(filter_flags(v), *ratios, 0.0, 0.0)
