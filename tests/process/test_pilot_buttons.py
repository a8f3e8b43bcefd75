"""The gamepad's buttons against the real processes, in MANUAL_CONTROL frames as
QGroundControl packs them (bit n while button n is down, 25 frames a second, buttons 16-31 in
buttons2), with ArduSub's default map: the arm button arms, the depth-hold button enters
ALT_HOLD, gain up raises PilotGain, the disarm button disarms. Each change of mode or arming is
in a HEARTBEAT at once: the first one after the vehicle says what it did carries the new
state, a small part of the 1 s HEARTBEAT period of simulation time after it.

The simulator runs in real time here, so the telemetry's stamps (10 Hz of simulation time)
are fine enough to time a HEARTBEAT against; every duration is counted in the vehicle's time.
"""

from __future__ import annotations

import time

import pytest
from pymavlink import mavutil

from auvlink.mavlink.modes import Mode
from auvlink.mavlink.statustext import TextAssembler

M = mavutil.mavlink
FRAME_S = 0.04
"""QGroundControl sends MANUAL_CONTROL at 25 Hz while a joystick is active."""
ARM, DEPTH_HOLD, DISARM, GAIN_INC = 6, 2, 4, 11
"""Buttons of ArduSub's default map (default_js_buttons)."""
AT_ONCE_S = 0.3
"""Simulation time within which the new state's HEARTBEAT must follow the report (the stamps
are 0.1 s apart; the periodic HEARTBEAT would come up to 1 s later)."""


class Gamepad:
    """A ground station's joystick: frames at QGC's rate, and every message heard, in order."""

    def __init__(self, stack) -> None:
        self.stack = stack
        self.link = stack.gcs()
        self.heard: list = []
        self._texts = TextAssembler()

    def frames(self, buttons: int, count: int) -> None:
        for _ in range(count):
            self.link.mav.manual_control_send(
                self.stack.sysid, 0, 0, 500, 0, buttons & 0xFFFF, buttons >> 16
            )
            deadline = time.time() + FRAME_S
            while (left := deadline - time.time()) > 0:
                msg = self.link.recv_match(blocking=True, timeout=left)
                if msg is None:
                    continue
                if msg.get_type() == "STATUSTEXT":
                    text = self._texts.add(msg)
                    if text is None:
                        continue
                    msg.whole_text = text
                self.heard.append(msg)

    def press(self, button: int) -> int:
        """Press and release ``button`` (a few frames each, then 1.5 s of neutral frames:
        longer than a HEARTBEAT period); where in ``heard`` it began."""
        start = len(self.heard)
        self.frames(1 << button, 3)
        self.frames(0, 40)
        return start

    def said(self, start: int, text: str) -> int:
        for i in range(start, len(self.heard)):
            if getattr(self.heard[i], "whole_text", None) == text:
                return i
        texts = [m.whole_text for m in self.heard[start:] if hasattr(m, "whole_text")]
        raise AssertionError(f"the vehicle did not say {text!r}: {texts}")


def stamp_before(heard: list, i: int) -> int:
    return next(m.time_boot_ms for m in reversed(heard[:i]) if hasattr(m, "time_boot_ms"))


def stamp_after(heard: list, i: int) -> int:
    return next(m.time_boot_ms for m in heard[i + 1 :] if hasattr(m, "time_boot_ms"))


def reported_at_once(pad: Gamepad, start: int, text: str, state) -> None:
    """After ``text``, the first HEARTBEAT has the new state, and it came at once."""
    said = pad.said(start, text)
    beat = next(i for i in range(said, len(pad.heard)) if pad.heard[i].get_type() == "HEARTBEAT")
    hb = pad.heard[beat]
    assert state(hb), f"the first HEARTBEAT after {text!r} is {hb}"
    late_ms = stamp_after(pad.heard, beat) - stamp_before(pad.heard, said)
    assert late_ms <= AT_ONCE_S * 1000, f"{text!r}: its HEARTBEAT came {late_ms} ms later"


def armed(hb) -> bool:
    return bool(hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)


@pytest.mark.timeout(120)
def test_the_default_buttons_arm_hold_depth_raise_the_gain_and_disarm_heard_at_once(stack):
    stack.sitl()
    stack.autopilot("--identity", "ardupilot")
    stack.wait_heartbeat()
    assert stack.recv("LOCAL_POSITION_NED", 15.0) is not None  # a fix: arming may go
    pad = Gamepad(stack)
    pad.frames(0, 10)

    at = pad.press(ARM)
    reported_at_once(pad, at, "Armed", armed)

    at = pad.press(DEPTH_HOLD)
    reported_at_once(
        pad, at, "Mode ALT_HOLD", lambda hb: hb.custom_mode == Mode.ALT_HOLD and armed(hb)
    )

    at = pad.press(GAIN_INC)
    pad.said(at, "#Gain is 75%")
    gains = [
        round(m.value, 3)
        for m in pad.heard[at:]
        if m.get_type() == "NAMED_VALUE_FLOAT" and m.name == "PilotGain"
    ]
    assert gains and gains[-1] == 0.75, gains

    at = pad.press(DISARM)
    reported_at_once(pad, at, "Disarmed", lambda hb: not armed(hb))
    beats = [m for m in pad.heard if m.get_type() == "HEARTBEAT"]
    assert beats[-1].custom_mode == Mode.ALT_HOLD and not armed(beats[-1])


@pytest.mark.timeout(120)
def test_a_button_set_to_a_function_the_vehicle_lacks_is_refused_and_buttons2_works(stack):
    stack.sitl()
    stack.autopilot("--identity", "ardupilot")
    stack.wait_heartbeat()
    link = stack.gcs()
    link.mav.param_set_send(stack.sysid, 1, b"BTN20_FUNCTION", 33, M.MAV_PARAM_TYPE_INT8)
    texts = TextAssembler()
    refusal = None
    deadline = time.time() + 10.0
    while refusal is None and time.time() < deadline:
        msg = link.recv_match(type="STATUSTEXT", blocking=True, timeout=0.5)
        refusal = texts.add(msg) if msg is not None else None
    assert refusal is not None and "lights1_dimmer (33)" in refusal, refusal
    value = stack.recv("PARAM_VALUE", 5.0, lambda p: p.param_id == "BTN20_FUNCTION")
    assert value is not None and value.param_value == 0
    link.mav.param_set_send(stack.sysid, 1, b"BTN20_FUNCTION", 7, M.MAV_PARAM_TYPE_INT8)
    value = stack.recv("PARAM_VALUE", 5.0, lambda p: p.param_id == "BTN20_FUNCTION")
    assert value is not None and value.param_value == 7  # mode_depth_hold
    pad = Gamepad(stack)
    pad.frames(0, 10)
    at = pad.press(20)  # in buttons2, as QGC packs buttons 16-31
    reported_at_once(pad, at, "Mode ALT_HOLD", lambda hb: hb.custom_mode == Mode.ALT_HOLD)
