"""Benchmark: `sitl --lockstep` + `autopilot --udp` as real processes, against the raw-UDP floor.

Runs the pair for a few wall-clock seconds with the vehicle station-keeping, with and without
`groundstation record`, alternating, several times (this VM's speed drifts: the medians are
reported), reading how much simulation time passed from the bus. Measures in the same run the
floor of the same exchange: ODOMETRY-sized datagrams echoed with HIL_ACTUATOR_CONTROLS-sized
answers between two processes over raw UDP, no MAVLink and no physics, waiting as the pair
waits (polling up to LOCKSTEP_SPIN, then sleeping) and, for comparison, sleeping at once.
Each run is measured after a warm-up longer than the recorder's queue lasts, so a recorder that
falls behind shows in the figure; the recorder's CPU share is printed beside it. With
``--calibrate`` the pair also runs beside a plain CPU load of 10 % and 20 % of a core: on a
machine whose two cores the pair keeps busy, what any other work costs it.
With ``--nav both`` the pair runs alternately with the ideal pose (``sitl --nav ideal``) and
with the navigation sensors and the autopilot's estimator (``--nav sensors``), no recorder, and
the cost ratio of the medians is printed: wall time per simulated second, and each process's
CPU time per simulated second.
Targets: 100x real time; recording at most 20 % slower; sensors at most 1.30 x ideal's cost.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import re
import select
import shutil
import socket
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import zenoh

from auvlink.mavlink.simlink import LOCKSTEP_SPIN
from tools.stack import Stack

FIX_BYTES, ANSWER_BYTES = 244, 93  # ODOMETRY and HIL_ACTUATOR_CONTROLS frames, MAVLink 2


def _receive(sock: socket.socket, spin: float) -> tuple[bytes, tuple] | None:
    """One datagram: polled for up to ``spin`` s, then waited for (0.2 s at most)."""
    end = time.perf_counter() + spin
    while True:
        try:
            return sock.recvfrom(2048, socket.MSG_DONTWAIT)
        except BlockingIOError:
            if time.perf_counter() >= end:
                break
            os.sched_yield()
    ready, _, _ = select.select([sock], [], [], 0.2)
    return sock.recvfrom(2048) if ready else None


def _echo(port: int, spin: float, stop) -> None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", port))
    answer = b"a" * ANSWER_BYTES
    while not stop.is_set():
        got = _receive(sock, spin)
        if got is not None:
            sock.sendto(answer, got[1])


def raw_udp_floor(seconds: float, spin: float, port: int = 47561) -> float:
    """Round trips per second of the bare exchange between two processes."""
    stop = mp.Event()
    proc = mp.Process(target=_echo, args=(port, spin, stop), daemon=True)
    proc.start()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    time.sleep(0.3)
    payload = b"f" * FIX_BYTES
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        sock.sendto(payload, ("127.0.0.1", port))
        if _receive(sock, spin) is not None:
            n += 1
    rate = n / (time.perf_counter() - t0)
    stop.set()
    proc.join(2)
    return rate


class SimClock:
    """The simulation time on the bus (sim/truth), read by an outside Zenoh session that
    subscribes only while it reads: a standing subscriber would load the machine it measures."""

    def __init__(self, endpoint: str, sysid: int) -> None:
        cfg = zenoh.Config()
        cfg.insert_json5("mode", json.dumps("peer"))
        cfg.insert_json5("scouting/multicast/enabled", "false")
        cfg.insert_json5("connect/endpoints", json.dumps([endpoint]))
        cfg.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
        self.key = f"auv/{sysid}/sim/truth"
        self.session = zenoh.open(cfg)

    def read(self, timeout: float = 5.0) -> float:
        """The time of the next truth record published."""
        sub = self.session.declare_subscriber(self.key, zenoh.handlers.FifoChannel(16))
        try:
            deadline = time.monotonic() + timeout
            while (sample := sub.handler.try_recv()) is None and time.monotonic() < deadline:
                time.sleep(0.001)
        finally:
            sub.undeclare()
        if sample is None:
            raise RuntimeError("no sim/truth on the bus")
        return json.loads(sample.payload.to_bytes())["t"]

    def close(self) -> None:
        self.session.close()


def cpu_seconds(pid: int) -> float:
    """CPU time (user + system) a process has used so far, all its threads."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _load(duty: float, stop) -> None:
    """A plain CPU load: busy ``duty`` of every 4 ms, asleep the rest."""
    while not stop.is_set():
        end = time.perf_counter() + 0.004 * duty
        while time.perf_counter() < end:
            pass
        time.sleep(0.004 * (1.0 - duty))


@dataclass
class PairRun:
    speed: float
    """Simulated seconds per wall second."""
    other_cpu: float
    """Share of one core used by the recorder (or the calibration load) meanwhile."""
    timing: str
    """The autopilot's control-loop timing line."""
    pair_cpu: tuple[float, float] = (0.0, 0.0)
    """CPU seconds of the simulator and of the autopilot per simulated second."""


TARGET_NAV_RATIO = 1.30


def lockstep_pair(
    seconds: float, rate: float, record: bool, warmup: float, load: float = 0.0,
    nav: str = "ideal",
) -> PairRun:  # fmt: skip
    """The real pair for ``seconds`` after ``warmup``: long enough for a recorder that falls
    behind to have filled its queue (QUEUE_CAPACITY samples), so that its steady pace is
    what is measured. ``load``: a plain CPU load on the side instead, as that share of one
    core. ``nav``: the simulator's navigation."""
    tmp = Path(tempfile.mkdtemp(prefix="bench-lockstep-"))
    stack = Stack(tmp, nav=nav)
    clock = SimClock(stack.zenoh, stack.sysid)
    stop = mp.Event()
    other = None
    try:
        if record:
            other = stack.recorder(tmp / "bench.mcap").pid
        sim = stack.sitl("--lockstep")
        ap = stack.autopilot("--rate", str(rate))
        stack.wait_heartbeat()
        stack.set_mode(16)
        stack.arm()
        if load > 0.0:
            hog = mp.Process(target=_load, args=(load, stop), daemon=True)
            hog.start()
            other = hog.pid
        time.sleep(warmup)
        c0 = cpu_seconds(other) if other else 0.0
        pair0 = cpu_seconds(sim.pid), cpu_seconds(ap.pid)
        t_start, w0 = clock.read(), time.perf_counter()
        time.sleep(seconds)
        t_end, wall = clock.read(), time.perf_counter() - w0
        c1 = cpu_seconds(other) if other else 0.0
        pair1 = cpu_seconds(sim.pid), cpu_seconds(ap.pid)
    finally:
        stop.set()
        clock.close()
        stack.close()
    timing = next((ln for ln in ap.output().splitlines() if "period" in ln), "")
    shutil.rmtree(tmp, ignore_errors=True)
    simulated = t_end - t_start
    pair_cpu = ((pair1[0] - pair0[0]) / simulated, (pair1[1] - pair0[1]) / simulated)
    return PairRun(simulated / wall, (c1 - c0) / wall, timing, pair_cpu)


def compare_navigation(args: argparse.Namespace) -> None:
    """The pair with the ideal pose and with the sensors, alternately; the cost ratio."""
    runs: dict[str, list[PairRun]] = {"ideal": [], "sensors": []}
    for k in range(args.repeats):
        for nav in runs:
            runs[nav].append(lockstep_pair(args.seconds, args.rate, False, args.warmup, nav=nav))
        print(
            f"run {k + 1}/{args.repeats}: ideal {runs['ideal'][-1].speed:.0f}x, "
            f"sensors {runs['sensors'][-1].speed:.0f}x",
            flush=True,
        )
    speed = {nav: statistics.median(r.speed for r in rs) for nav, rs in runs.items()}
    for nav, rs in runs.items():
        sim = statistics.median(r.pair_cpu[0] for r in rs)
        autopilot = statistics.median(r.pair_cpu[1] for r in rs)
        print(
            f"lockstep pair, --nav {nav}: {speed[nav]:.0f}x real time (median of "
            f"{args.repeats}); CPU per simulated s: sitl {1e3 * sim:.1f} ms, autopilot "
            f"{1e3 * autopilot:.1f} ms"
        )
    cpu = {nav: statistics.median(sum(r.pair_cpu) for r in rs) for nav, rs in runs.items()}
    print(
        f"sensors / ideal, CPU of the pair per simulated s (the figure to trust on a shared "
        f"machine): {cpu['sensors'] / cpu['ideal']:.2f} of medians"
    )
    pairs = [i.speed / s.speed for i, s in zip(runs["ideal"], runs["sensors"], strict=True)]
    print(
        f"sensors / ideal, wall per simulated s: {speed['ideal'] / speed['sensors']:.2f} of "
        f"medians; pairs {min(pairs):.2f}-{max(pairs):.2f} (target at most {TARGET_NAV_RATIO:.2f})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="wall seconds measured per run")
    ap.add_argument(
        "--warmup",
        type=float,
        default=5.0,
        help="wall seconds before measuring (more than the recorder's queue holds)",
    )
    ap.add_argument("--repeats", type=int, default=3, help="runs with and without recording")
    ap.add_argument("--rate", type=float, default=100.0, help="control rate, Hz")
    ap.add_argument(
        "--calibrate",
        action="store_true",
        help="also run the pair beside a plain CPU load of 10 %% and 20 %% of a core",
    )
    ap.add_argument(
        "--nav",
        choices=("ideal", "sensors", "both"),
        default="ideal",
        help="the simulator's navigation; both: ideal and sensors alternately, their cost ratio",
    )
    args = ap.parse_args()
    if args.nav == "both":
        compare_navigation(args)
        return
    plain, recorded, timing = [], [], ""
    for k in range(args.repeats):
        run = lockstep_pair(args.seconds, args.rate, False, args.warmup, nav=args.nav)
        plain.append(run.speed)
        timing = run.timing
        recorded.append(lockstep_pair(args.seconds, args.rate, True, args.warmup, nav=args.nav))
        print(
            f"run {k + 1}/{args.repeats}: {plain[-1]:.0f}x, recording {recorded[-1].speed:.0f}x "
            f"(recorder {100 * recorded[-1].other_cpu:.0f} % of a core)",
            flush=True,
        )
    speed = statistics.median(plain)
    with_record = statistics.median(r.speed for r in recorded)
    recorder_cpu = statistics.median(r.other_cpu for r in recorded)
    floor = raw_udp_floor(min(args.seconds, 5.0), LOCKSTEP_SPIN)
    sleeping_floor = raw_udp_floor(min(args.seconds, 5.0), 0.0)
    print(
        f"lockstep pair: {speed:.0f}x real time (median of {args.repeats}; "
        f"{min(plain):.0f}-{max(plain):.0f}) at {args.rate:g} Hz control, physics 400 Hz "
        f"(4 steps per tick); {speed * args.rate:.0f} exchanges/s; target 100x"
    )
    speeds = [r.speed for r in recorded]
    print(
        f"with groundstation record: {with_record:.0f}x ({min(speeds):.0f}-{max(speeds):.0f}), "
        f"{100 * (1 - with_record / speed):.0f} % slower; target at most 20 %; the recorder "
        f"used {100 * recorder_cpu:.0f} % of a core ({with_record * args.rate * 6:,.0f} msg/s)"
    )
    if args.calibrate:
        for duty in (0.1, 0.2):
            run = lockstep_pair(args.seconds, args.rate, False, args.warmup, load=duty)
            print(
                f"beside a plain CPU load of {100 * run.other_cpu:.0f} % of a core: "
                f"{run.speed:.0f}x, {100 * (1 - run.speed / speed):.0f} % slower",
                flush=True,
            )
    print(
        f"raw UDP floor, waiting as the pair waits: {floor:.0f} exchanges/s "
        f"({floor / args.rate:.0f}x at {args.rate:g} Hz); pair / floor = "
        f"{speed * args.rate / floor:.2f}"
    )
    print(
        f"raw UDP floor, sleeping at once: {sleeping_floor:.0f} exchanges/s "
        f"({sleeping_floor / args.rate:.0f}x)"
    )
    print(f"autopilot: {re.sub(r'; fixes.*', '', timing.removeprefix('autopilot: '))}")


if __name__ == "__main__":
    main()
