"""MAVLink 2 signing on the real autopilot: only the key holder commands it, unsigned and
replayed packets change nothing and are counted, and a key others can read is refused."""

import os
import subprocess
import time

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink2

from auvlink.mavlink.signing import write_signing_key
from tools.stack import BIN, Stack

M = mavutil.mavlink
KEY = bytes(range(32))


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


def groundstation(stack, key_file, *args):
    return subprocess.run(
        [
            str(BIN / "groundstation"),
            "--connect",
            f"udpin:127.0.0.1:{stack.gcs_port}",
            "--signing-key",
            str(key_file),
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )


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

    assert groundstation(stack, key_file, "mode", "POSHOLD").returncode == 0
    armed_by_key = groundstation(stack, key_file, "arm")
    assert armed_by_key.returncode == 0, armed_by_key.stderr
    assert armed(stack)

    signer = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    signer.signing.secret_key = KEY
    signer.signing.sign_outgoing = True
    signer.signing.timestamp = int((time.time() - 1420070400) * 1e5)
    signer.signing.link_id = 7
    disarm = signer.command_long_encode(
        stack.sysid, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0
    ).pack(signer)
    target = next(iter(m.clients))  # the autopilot's ground-link socket
    m.port.sendto(disarm, target)
    assert stack.recv("HEARTBEAT", 5.0, lambda h: not h.base_mode & 128) is not None
    assert groundstation(stack, key_file, "arm").returncode == 0
    assert armed(stack)
    for _ in range(5):
        m.port.sendto(disarm, target)  # the same signed bytes again: a replay
    time.sleep(1.0)
    assert armed(stack)
    stack.ap.stop()
    rejected = int(stack.ap.output().split("unsigned or badly signed ")[1].split(";")[0])
    assert rejected >= 20 + 5


def test_a_key_file_others_can_read_is_refused(tmp_path, key_file):
    os.chmod(key_file, 0o644)
    run = subprocess.run(
        [
            str(BIN / "autopilot"),
            "--udp",
            "--signing-key",
            str(key_file),
            "--state-dir",
            str(tmp_path / "s"),
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert run.returncode == 2
    assert "readable by others" in run.stderr and run.stderr.count("\n") == 1
