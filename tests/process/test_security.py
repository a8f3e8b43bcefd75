"""MAVLink 2 signing on the real autopilot: only the key holder commands it, unsigned and
replayed packets change nothing and are counted, and a key others can read is refused."""

import os
import time

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink2

from auvlink.mavlink.modes import Mode
from auvlink.mavlink.signing import write_signing_key
from tests.support.processes import groundstation, run
from tests.support.text import number
from tools.stack import Stack

M = mavutil.mavlink
KEY = bytes(range(32))
OTHER_KEY = bytes(reversed(KEY))


@pytest.fixture
def key_file(tmp_path):
    path = tmp_path / "key.hex"
    write_signing_key(path, KEY)
    return path


@pytest.fixture
def stack(tmp_path, key_file):
    s = Stack(tmp_path)
    s.sitl("--lockstep")
    s.ap = s.autopilot("--signing-key", str(key_file))
    yield s
    s.close()


def signed_sender(key: bytes, link_id: int) -> mavlink2.MAVLink:
    """A MAVLink 2 sender signing with ``key``, its timestamp now (as a ground station's)."""
    signer = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    signer.signing.secret_key = key
    signer.signing.sign_outgoing = True
    signer.signing.timestamp = int((time.time() - 1420070400) * 1e5)
    signer.signing.link_id = link_id
    return signer


def rejected(stack) -> int:
    """Packets the stopped autopilot dropped as unsigned or badly signed (its exit line)."""
    return int(number(stack.ap.output(), "unsigned or badly signed"))


def armed(stack) -> bool:
    """The armed flag of the newest HEARTBEAT: heartbeats queued while another ground station
    held the port are stale, so read for a little over one heartbeat period."""
    newest = None
    deadline = time.monotonic() + 1.5
    while time.monotonic() < deadline or newest is None:
        hb = stack.recv("HEARTBEAT", 5.0, lambda m: m.get_srcSystem() == stack.sysid)
        assert hb is not None, "the vehicle stopped sending HEARTBEAT"
        newest = hb
    return bool(newest.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)


def test_unsigned_and_replayed_commands_change_nothing(stack, key_file):
    stack.wait_heartbeat()  # the vehicle signs; an unsigned listener still reads it
    m = stack.gcs()
    for _ in range(20):
        m.mav.command_long_send(
            stack.sysid, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        )
        time.sleep(0.02)
    assert m.recv_match(type="COMMAND_ACK", blocking=True, timeout=1.0) is None
    assert not armed(stack)

    assert groundstation(stack, "mode", "POSHOLD", signing_key=key_file).returncode == 0
    armed_by_key = groundstation(stack, "arm", signing_key=key_file)
    assert armed_by_key.returncode == 0, armed_by_key.stderr
    assert armed(stack)

    signer = signed_sender(KEY, link_id=7)
    disarm = signer.command_long_encode(
        stack.sysid, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0
    ).pack(signer)
    target = next(iter(m.clients))  # the autopilot's ground-link socket
    m.port.sendto(disarm, target)
    assert stack.recv("HEARTBEAT", 5.0, lambda h: not h.base_mode & 128) is not None
    assert groundstation(stack, "arm", signing_key=key_file).returncode == 0
    assert armed(stack)
    for _ in range(5):
        m.port.sendto(disarm, target)  # the same signed bytes again: a replay
    time.sleep(1.0)
    assert armed(stack)
    assert stack.ap.stop() == 0
    assert rejected(stack) >= 20 + 5


def test_commands_signed_with_another_key_change_nothing_and_are_counted(stack, key_file, tmp_path):
    """A ground station whose key is not the vehicle's: it cannot even find the vehicle (its
    signatures do not check), and its correctly formed, freshly signed commands are dropped."""
    stack.wait_heartbeat()
    other_key = tmp_path / "other.hex"
    write_signing_key(other_key, OTHER_KEY)
    lost = groundstation(stack, "arm", "--wait", 3, signing_key=other_key)
    assert lost.returncode == 2 and "bad or missing signature" in lost.stderr
    m = stack.gcs()
    target = next(iter(m.clients))  # the autopilot's ground-link socket
    impostor = signed_sender(OTHER_KEY, link_id=3)
    commands = [
        impostor.command_long_encode(
            stack.sysid, 1, M.MAV_CMD_DO_SET_MODE, 0, 1, Mode.POSHOLD, 0, 0, 0, 0, 0
        ),
        impostor.command_long_encode(
            stack.sysid, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        ),
    ]
    for _ in range(10):
        for command in commands:
            m.port.sendto(command.pack(impostor), target)  # packed anew: fresh timestamps
        time.sleep(0.02)
    assert m.recv_match(type="COMMAND_ACK", blocking=True, timeout=1.0) is None
    hb = stack.recv("HEARTBEAT", 5.0, lambda h: h.get_srcSystem() == stack.sysid)
    assert hb.custom_mode == Mode.MANUAL and not armed(stack)
    assert stack.ap.stop() == 0
    assert rejected(stack) >= 2 * 10


def test_a_key_file_others_can_read_is_refused(tmp_path, key_file):
    os.chmod(key_file, 0o644)
    done = run("autopilot", "--udp", "--signing-key", key_file, "--state-dir", tmp_path / "s")
    assert done.returncode == 2
    assert "readable by others" in done.stderr and done.stderr.count("\n") == 1
