"""A GUIDED velocity target streamed as ArduSub's docs stream it (SET_POSITION_TARGET_LOCAL_NED,
type_mask 0x0DC7, renewed at 5 Hz) against the real `sitl` and `autopilot`: flown at its speed
for as long as it is renewed, then braked once it stops (3 s of the sender's clock).

Speeds are measured in the vehicle's own time (LOCAL_POSITION_NED time_boot_ms), never the
wall clock's.
"""

import time

import pytest
from pymavlink import mavutil

M = mavutil.mavlink
VELOCITY_ONLY = 0x0DC7
NORTH_MPS = 0.3


def newest(gcs, kind: str, timeout: float = 5.0):
    msg = gcs.recv_match(type=kind, blocking=True, timeout=timeout)
    assert msg is not None, f"no {kind}"
    while (newer := gcs.recv_match(type=kind, blocking=False)) is not None:
        msg = newer
    return msg


def test_a_velocity_target_renewed_at_5_hz_is_flown_then_braked(stack):
    stack.sitl("--lockstep")
    stack.autopilot()
    stack.wait_heartbeat()
    assert stack.set_mode(4).result == M.MAV_RESULT_ACCEPTED
    assert stack.arm().result == M.MAV_RESULT_ACCEPTED
    gcs = stack.gcs()
    boot = time.time()

    def renew() -> None:
        gcs.mav.set_position_target_local_ned_send(
            int(1e3 * (time.time() - boot)), stack.sysid, 1, M.MAV_FRAME_LOCAL_NED,
            VELOCITY_ONLY, 0, 0, 0, NORTH_MPS, 0, 0, 0, 0, 0, 0, 0,
        )  # fmt: skip

    samples = []
    end = time.time() + 12.0
    while time.time() < end:
        renew()
        samples.append(newest(gcs, "LOCAL_POSITION_NED", 1.0))
        time.sleep(0.2)
    steady = [s for s in samples if s.vx > 0.29]
    assert steady, [round(s.vx, 3) for s in samples]
    first, last = steady[0], samples[-1]
    sim_s = (last.time_boot_ms - first.time_boot_ms) / 1e3
    assert sim_s > 5.0
    assert (last.x - first.x) / sim_s == pytest.approx(NORTH_MPS, abs=0.02)
    assert abs(last.vx - NORTH_MPS) < 0.02  # still at speed at the last renewal
    deadline = time.time() + 15.0  # the target expires 3 s after it stopped, then brakes
    while (now := newest(gcs, "LOCAL_POSITION_NED")).vx > 0.01 or abs(now.x - last.x) < 0.05:
        assert time.time() < deadline, f"never braked: vx {now.vx:.3f}"
    held = newest(gcs, "LOCAL_POSITION_NED")
    later = held
    while (later.time_boot_ms - held.time_boot_ms) < 5000:
        later = newest(gcs, "LOCAL_POSITION_NED")
        assert time.time() < deadline + 30.0
    assert abs(later.x - held.x) < 0.05 and abs(later.vx) < 0.01  # holds where it braked
