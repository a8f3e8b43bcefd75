"""MAV_CMD_COMPONENT_ARM_DISARM.

param1 must be exactly 1 (arm) or 0 (disarm): NaN or 0.7 must not disarm a vehicle in flight
(ArduPilot refuses them too). Arming runs the pre-arm checks ARMING_CHECK enables
(``autopilot.core.arming_checks``); param2 21196 forces it past them, as ArduPilot's magic
value skips its pre-arm checks. Arming gives back the thrusters the
monitor had dropped, as a restart of the vehicle would; the ground station hears it after
the ack.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.commander import Outcome
from autopilot.mavlink.command_service import Reply
from auvlink.mavlink.statustext import statustext
from auvlink.mavlink.values import FORCE_ARM_DISARM

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard


def arm_disarm(v: Onboard, msg: mavlink.MAVLink_message) -> Reply:
    """Arm (param1 exactly 1) or disarm (0); param2 21196 arms past the pre-arm checks. Refused:
    any other param1, and arming while a check ARMING_CHECK enables fails: no fresh fix, the
    estimate's test ratios or uncertainty at or over FS_EKF_THRESH (`PreArm: EKF ...`), a
    battery below a failsafe threshold. Arming gives back the thrusters the monitor dropped."""
    c = v.commander
    was_armed = c.armed
    if msg.param1 == 1.0:
        outcome = c.arm(force=msg.param2 == FORCE_ARM_DISARM)
    elif msg.param1 == 0.0:
        outcome = c.disarm()
    else:
        return Reply.of(Outcome(False, "Arm/disarm refused: param1 must be 1 or 0"))
    if not (c.armed and not was_armed):
        return Reply.of(outcome)
    back = v.failed_thrusters
    v.controller.clear_failures()
    v.failed_thrusters = ()
    if not back:
        return Reply.of(outcome)
    text = f"Thrusters back in the allocation: {', '.join(back)}"
    v.log.append(text)
    return Reply.of(outcome, *statustext(text, mavlink.MAV_SEVERITY_INFO))


HANDLERS = {mavlink.MAV_CMD_COMPONENT_ARM_DISARM: arm_disarm}
