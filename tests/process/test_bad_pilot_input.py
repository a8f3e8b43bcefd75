"""Hostile pilot input and targets against the real processes: a joystick flood, values out
of every range, a sender that is not SYSID_MYGCS, targets the vehicle cannot fly. Each is
refused or clamped, with a text where MAVLink has no ack, and a vehicle holding station holds.
"""

import math
import time

import pytest
from pymavlink import mavutil

from auvlink.mavlink.modes import Mode
from auvlink.mavlink.statustext import TextAssembler
from tests.support.text import number

M = mavutil.mavlink
POSHOLD = Mode.POSHOLD


def position(stack, after_ms=0, timeout=60.0):
    msg = stack.recv("LOCAL_POSITION_NED", timeout, lambda m: m.time_boot_ms >= after_ms)
    assert msg is not None, "telemetry stopped"
    return msg


def heard_texts(stack) -> list[str]:
    """Every whole STATUSTEXT (chunks joined) the ground station hears from now on, whichever
    read takes it off the link: a text that arrives while the test waits for another message
    is kept, not lost."""
    said, assembler = [], TextAssembler()

    def keep(_link, msg) -> None:
        if msg.get_type() == "STATUSTEXT":
            text = assembler.add(msg)
            if text is not None:
                said.append(text)

    stack.gcs().message_hooks.append(keep)
    return said


def wait_said(stack, said, words, timeout=30.0) -> bool:
    """Read the link until a text with ``words`` has been heard (True) or ``timeout`` passed."""
    deadline = time.time() + timeout
    while not any(words in t for t in said):
        if time.time() > deadline:
            return False
        stack.gcs().recv_match(blocking=True, timeout=0.2)
    return True


@pytest.mark.timeout(240)
def test_a_flood_of_hostile_pilot_input_leaves_a_holding_vehicle_where_it_is(stack):
    stack.sitl("--lockstep")
    ap = stack.autopilot("--identity", "ardupilot")
    stack.wait_heartbeat()
    assert stack.set_mode(POSHOLD).result == M.MAV_RESULT_ACCEPTED
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    held = position(stack)
    gcs = stack.gcs()
    stranger = mavutil.mavlink.MAVLink(None, 42, 1)  # not SYSID_MYGCS
    stranger_bytes = M.MAVLink_manual_control_message(stack.sysid, 1000, 1000, 1000, 1000, 0).pack(
        stranger
    )
    said = heard_texts(stack)
    for k in range(3000):  # a flood: neutral sticks, as fast as the socket takes them
        gcs.mav.manual_control_send(stack.sysid, 0, 0, 500, 0, 0)
        if k % 10 == 0:
            gcs.write(stranger_bytes)
    # the flood drains (a burst beyond the socket's buffer is lost in the kernel, as on any
    # link): a command answered after it says the autopilot has read what came before, so
    # what follows arrives
    stack.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, timeout=30.0)
    assert wait_said(stack, said, "Pilot input from system 42 ignored"), said
    gcs.mav.manual_control_send(stack.sysid, 32767, 32767, 32767, 32767, 0)  # axes "unused"
    gcs.mav.set_position_target_global_int_send(
        0, stack.sysid, 1, M.MAV_FRAME_GLOBAL_INT, 0b110111111000,
        -300_000_000, 450_000_000, -5.0, 0, 0, 0, 0, 0, 0, 0, 0,
    )  # fmt: skip  # 10 000 km away, and not in GUIDED
    gcs.mav.set_position_target_local_ned_send(
        0, stack.sysid, 1, M.MAV_FRAME_LOCAL_NED, 0b110111000111,
        0, 0, 0, math.nan, 0.0, 0.0, 0, 0, 0, 0, 0,
    )  # fmt: skip  # a NaN velocity
    assert wait_said(stack, said, "not in GUIDED"), said
    later = position(stack, held.time_boot_ms + 30_000)
    moved = math.dist((later.x, later.y, later.z), (held.x, held.y, held.z))
    assert moved < 0.05  # 30 s of the vehicle's time: the held point did not move
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.custom_mode == POSHOLD  # nothing the flood said changed the mode
    # Once the stream stops, the pilot-input failsafe acts (FS_PILOT_INPUT 2, ArduSub's
    # default: disarm), after FS_PILOT_TIMEOUT of the pilot's own (wall) clock.
    assert wait_said(stack, said, "Lost manual control"), said
    disarmed = stack.recv(
        "HEARTBEAT", 5.0, lambda m: not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    )
    assert disarmed is not None
    assert ap.stop() == 0
    assert number(ap.output(), "failed messages") == 0  # each refused by a check, not by luck
