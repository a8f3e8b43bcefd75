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


def position(stack, after_ms=0):
    msg = stack.recv("LOCAL_POSITION_NED", 10.0, lambda m: m.time_boot_ms >= after_ms)
    assert msg is not None, "telemetry stopped"
    return msg


def texts_until(stack, seconds):
    """Whole STATUSTEXTs (chunks joined) heard for ``seconds`` of wall time."""
    gcs, out, deadline = stack.gcs(), [], time.time() + seconds
    assembler = TextAssembler()
    while time.time() < deadline:
        msg = gcs.recv_match(type="STATUSTEXT", blocking=True, timeout=0.2)
        text = assembler.add(msg) if msg is not None else None
        if text is not None:
            out.append(text)
    return out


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
    for k in range(3000):  # a flood: neutral sticks, as fast as the socket takes them
        gcs.mav.manual_control_send(stack.sysid, 0, 0, 500, 0, 0)
        if k % 10 == 0:
            gcs.write(stranger_bytes)
    said = texts_until(stack, 1.0)  # the flood drains (a burst beyond the socket's buffer is
    # lost in the kernel, as on any link): what follows must arrive
    gcs.mav.manual_control_send(stack.sysid, 32767, 32767, 32767, 32767, 0)  # axes "unused"
    gcs.mav.set_position_target_global_int_send(
        0, stack.sysid, 1, M.MAV_FRAME_GLOBAL_INT, 0b110111111000,
        -300_000_000, 450_000_000, -5.0, 0, 0, 0, 0, 0, 0, 0, 0,
    )  # fmt: skip  # 10 000 km away, and not in GUIDED
    gcs.mav.set_position_target_local_ned_send(
        0, stack.sysid, 1, M.MAV_FRAME_LOCAL_NED, 0b110111000111,
        0, 0, 0, math.nan, 0.0, 0.0, 0, 0, 0, 0, 0,
    )  # fmt: skip  # a NaN velocity
    said += texts_until(stack, 3.0)
    assert any("Pilot input from system 42 ignored" in t for t in said), said
    assert any("not in GUIDED" in t for t in said), said
    later = position(stack, held.time_boot_ms + 30_000)
    moved = math.dist((later.x, later.y, later.z), (held.x, held.y, held.z))
    assert moved < 0.05  # 30 s of the vehicle's time: the held point did not move
    hb = stack.recv("HEARTBEAT", 5.0)
    assert hb.custom_mode == POSHOLD  # nothing the flood said changed the mode
    # Once the stream stops, the pilot-input failsafe acts (FS_PILOT_INPUT 2, ArduSub's
    # default: disarm), after FS_PILOT_TIMEOUT of the pilot's own (wall) clock.
    assert any("Lost manual control" in t for t in said + texts_until(stack, 4.0))
    disarmed = stack.recv(
        "HEARTBEAT", 5.0, lambda m: not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    )
    assert disarmed is not None
    assert ap.stop() == 0
    assert number(ap.output(), "failed messages") == 0  # each refused by a check, not by luck
