"""Pilot input on the wire: MANUAL_CONTROL (a gamepad) and RC_CHANNELS_OVERRIDE.

As ArduSub, only the ground station whose system id is SYSID_MYGCS may pilot, and only
input addressed to this vehicle counts; input from another system is ignored, said once per
sender (MAVSDK, for one, speaks as system 245 where ArduSub expects 255). RC channels follow
ArduSub's map (3 throttle, 4 yaw, 5 forward, 6 lateral); 0 and 65535 release a channel (there
is no radio behind it: neutral), and a PWM outside 1100-1900 us is clamped and said.
MANUAL_CONTROL's buttons (and the 16 of its buttons2 extension, as QGroundControl packs them)
act as BTNn_FUNCTION / BTNn_SFUNCTION say, before the sticks of the same frame, as ArduSub's
joystick.cpp; what they did is said in STATUSTEXT. Decoding is here; what the sticks and
buttons mean is ``autopilot/core/pilot.py``, ``autopilot/core/buttons.py`` and the modes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import common as mavlink

from autopilot.core.button_actions import pilot_buttons
from autopilot.core.pilot import PWM_NEUTRAL, PWM_SPAN, pwm_to_stick
from auvlink.mavlink.statustext import statustext

if TYPE_CHECKING:
    from autopilot.mavlink.onboard import Onboard

PILOT_CHANNELS = (3, 4, 5, 6)
"""ArduSub's throttle, yaw, forward and lateral channels."""
RELEASED = (0, 65535)
PWM_MIN, PWM_MAX = PWM_NEUTRAL - PWM_SPAN, PWM_NEUTRAL + PWM_SPAN


class PilotInputService:
    """Takes pilot input for the vehicle, from its ground station only."""

    def __init__(self, onboard: Onboard) -> None:
        self.onboard = onboard
        self._told: set[int] = set()
        """Systems already told that their pilot input is ignored."""
        self._clamped = False

    def _from_my_gcs(self, msg: mavlink.MAVLink_message) -> list | None:
        """None if the message may pilot; else what to say (once per sender)."""
        source, mine = msg.get_srcSystem(), self.onboard.commander.pilot.my_gcs
        if source == mine:
            return None
        if source in self._told:
            return []
        self._told.add(source)
        return statustext(f"Pilot input from system {source} ignored: SYSID_MYGCS is {mine}")

    def manual_control(self, msg: mavlink.MAVLink_message, now: float) -> list:
        if msg.target != self.onboard.sysid:
            return []
        refusal = self._from_my_gcs(msg)
        if refusal is not None:
            return refusal
        commander = self.onboard.commander
        said = pilot_buttons(commander, msg.buttons | msg.buttons2 << 16)
        commander.pilot.manual_control(msg.x, msg.y, msg.z, msg.r, now)
        self.onboard.failsafes.pilot_heard(now)
        return [
            m
            for outcome in said
            for m in statustext(
                outcome.text,
                mavlink.MAV_SEVERITY_INFO if outcome.accepted else mavlink.MAV_SEVERITY_WARNING,
            )
        ]

    def rc_override(self, msg: mavlink.MAVLink_message, now: float) -> list:
        if msg.target_system != self.onboard.sysid:
            return []
        refusal = self._from_my_gcs(msg)
        if refusal is not None:
            return refusal
        channels: dict[int, float] = {}
        out_of_range = []
        for n in PILOT_CHANNELS:
            pwm = getattr(msg, f"chan{n}_raw")
            if pwm in RELEASED:
                continue
            if not PWM_MIN <= pwm <= PWM_MAX:
                out_of_range.append(f"{n}: {pwm}")
            channels[n] = pwm_to_stick(pwm)
        self.onboard.commander.pilot.rc_override(channels, now)
        self.onboard.failsafes.pilot_heard(now)
        if out_of_range and not self._clamped:
            self._clamped = True  # said once per burst: a stream would flood the link
            return statustext(
                f"RC override clamped to {PWM_MIN}-{PWM_MAX} us (channel {', '.join(out_of_range)})"
            )
        self._clamped = bool(out_of_range)
        return []
