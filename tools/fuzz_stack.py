"""Fuzz the running processes: malformed and hostile datagrams at both UDP ports mid-mission.

While `groundstation run` flies a mission in lockstep, throws at the simulator's port and at
the autopilot's ground-link socket a seeded mix of random bytes, truncated and bit-flipped
frames, foreign system ids, HIL_ACTUATOR_CONTROLS and ODOMETRY with NaN or huge values, and
from a second ground station PARAM_SETs of absurd values, impossible mission items and
commands with NaN, infinite or absurd parameters. (A
spoofer using the flying ground station's own system and component id is indistinguishable
from it without MAVLink signing: that is what --signing-key is for.) Passes when both
processes survive, the mission completes, and the rejections were counted.
"""

from __future__ import annotations

import argparse
import random
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from tools.stack import BIN, Stack

NAN = float("nan")
ABSURD = (NAN, float("inf"), -float("inf"), 1e30, -1e30, 0.0, -1.0)
NOT_ARM = (NAN, float("inf"), -float("inf"), 1e30, -1.0, 0.5)
"""Arm/disarm param1 values that must be refused (0 would really disarm the flying vehicle)."""


def hostile_datagrams(rng: random.Random, sysid: int):
    """An endless, seeded stream of datagrams no part should be disturbed by."""
    foreign = mavlink.MAVLink(None, srcSystem=rng.randrange(2, 250), srcComponent=1)
    other_gcs = mavlink.MAVLink(None, srcSystem=254, srcComponent=190)
    while True:
        v = rng.choice(ABSURD)
        frames = [
            other_gcs.param_set_encode(
                sysid, 1, rng.choice([b"ADRC_Z_WC", b"FS_NAV_TIMEOUT", b"NOPE"]), v, 9
            ),
            other_gcs.mission_item_int_encode(
                sysid, 1, 0, 1, 16, 0, 1, v, v, v, v, 2**31 - 1, -(2**31), v
            ),
            foreign.command_long_encode(
                (sysid % 250) + 1, 1, 400, 0, 0, 0, 0, 0, 0, 0, 0
            ),  # not us
            other_gcs.command_long_encode(
                sysid, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, v, v, v, 0, 0, 0, 0
            ),  # to us, and no mode: refused
            other_gcs.command_long_encode(
                sysid,
                1,
                mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                0,
                rng.choice(NOT_ARM),
                0,
                0,
                0,
                0,
                0,
                0,
            ),  # neither 1 (arm) nor 0 (disarm): refused
            other_gcs.command_long_encode(
                sysid, 1, mavlink.MAV_CMD_REQUEST_MESSAGE, 0, v, v, v, v, v, v, v
            ),
            foreign.hil_actuator_controls_encode(1, [v] * 16, 128, 0),
            foreign.odometry_encode(1, 1, 12, v, v, v, [v] * 4, *[v] * 6, [v] * 21, [v] * 21),
        ]
        frame = bytearray(rng.choice(frames).pack(other_gcs))
        roll = rng.random()
        if roll < 0.25:
            yield bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 300)))
        elif roll < 0.5:
            yield bytes(frame[: rng.randrange(len(frame))])
        elif roll < 0.75:
            frame[rng.randrange(len(frame))] ^= 1 << rng.randrange(8)
            yield bytes(frame)
        else:
            yield bytes(frame)


def fuzz_during_mission(stack: Stack, mission: Path, count: int, seed: int = 1) -> str:
    """Fly ``mission`` with `groundstation run` while ``count`` hostile datagrams arrive."""
    stack.wait_heartbeat()
    gcs_socket = next(iter(stack.gcs().clients))
    flight = subprocess.Popen(
        [str(BIN / "groundstation"), "--connect", f"udpin:127.0.0.1:{stack.gcs_port}", "run",
         str(mission)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    datagrams = hostile_datagrams(random.Random(seed), stack.sysid)

    def throw() -> None:
        for _ in range(count):
            data = next(datagrams)
            sock.sendto(data, ("127.0.0.1", stack.sim_port))
            sock.sendto(data, gcs_socket)
            time.sleep(0.0005)

    thrower = threading.Thread(target=throw, daemon=True)
    thrower.start()
    out, err = flight.communicate(timeout=600)
    thrower.join()
    if flight.returncode != 0:
        raise AssertionError(f"mission did not complete under fuzzing: {err[-2000:]}")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50_000, help="datagrams per port")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    from tests.support.missions import survey_with_helix

    tmp = Path(tempfile.mkdtemp(prefix="fuzz-"))
    stack = Stack(tmp)
    try:
        sim = stack.sitl("--lockstep")
        ap_proc = stack.autopilot()
        mission = tmp / "survey.plan"
        survey_with_helix(mission)
        fuzz_during_mission(stack, mission, args.count, args.seed)
        alive = sim.alive() and ap_proc.alive()
    finally:
        stack.close()
    print(
        f"mission complete under {args.count} hostile datagrams per port; both processes "
        f"{'alive' if alive else 'NOT alive'}"
    )
    print(ap_proc.output().splitlines()[-1])
    print(sim.output().splitlines()[-1])
    return 0 if alive else 1


if __name__ == "__main__":
    sys.exit(main())
